//! `csea bench`: runs `csea_study::bench` and prints its report line by line.

use crate::output::Result;

fn say(line: &str) {
    println!("{line}");
}

pub fn bench(designs: u64, repeat: usize) -> Result<()> {
    csea_study::bench::bench(designs, repeat, &say)
}

pub fn equal_accuracy(target: f64, stride: usize) -> Result<()> {
    csea_study::bench::equal_accuracy(target, stride, &say)
}

pub fn analysis(designs: u64) -> Result<()> {
    csea_study::bench::analysis(designs, &say)
}
