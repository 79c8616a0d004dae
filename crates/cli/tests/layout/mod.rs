//! What can be checked of a figure from its SVG: its size (and the PNG's), the texts it holds, every
//! text inside the canvas and clear of every other text, and every legend entry clear of the data
//! lines. Text boxes are measured with the committed font's advance widths (the font the figures
//! name), at the SVG's font size; legend entries are found by the shape `legend_strip` draws
//! them in (a short horizontal line sample, its text 8 px right of it).

use ab_glyph::{Font, FontRef};

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// A box in SVG pixels: x0 ≤ x1, y0 ≤ y1.
#[derive(Debug, Clone, Copy)]
pub struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    /// The box shrunk by `f` of its height on every side: glyph boxes include the font's
    /// ascent and descent, which rarely carry ink together.
    fn inset(&self, f: f64) -> Rect {
        let d = f * (self.y1 - self.y0).min(self.x1 - self.x0);
        Rect { x0: self.x0 + d, y0: self.y0 + d, x1: self.x1 - d, y1: self.y1 - d }
    }
    /// Whether the segment a–b passes through the box (Liang–Barsky clipping).
    fn crossed_by(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in
            [(-dx, a.0 - self.x0), (dx, self.x1 - a.0), (-dy, a.1 - self.y0), (dy, self.y1 - a.1)]
        {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        t0 <= t1
    }
}

/// One `<text>` element: its content and the box its glyphs take.
#[derive(Debug, Clone)]
pub struct Text {
    pub content: String,
    pub rect: Rect,
    /// Its font size, and whether it is rotated.
    pub size: f64,
    pub rotated: bool,
}

/// The parts of an SVG the checks read.
#[derive(Debug)]
pub struct Svg {
    pub width: f64,
    pub height: f64,
    pub texts: Vec<Text>,
    /// `<polyline>`s: data lines, and legend samples among them.
    pub lines: Vec<Vec<(f64, f64)>>,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(&tag[at..at + tag[at..].find('"')?])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).and_then(|v| v.trim_end_matches("px").parse().ok()).unwrap_or(0.0)
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The width in pixels of `text` at font size `size` (advance widths, no kerning).
fn text_width(font: &FontRef, text: &str, size: f64) -> f64 {
    let units: f32 = text.chars().map(|c| font.h_advance_unscaled(font.glyph_id(c))).sum();
    units as f64 / font.units_per_em().unwrap_or(2048.0) as f64 * size
}

pub fn parse(svg: &str) -> Svg {
    let font = FontRef::try_from_slice(FONT).expect("the committed font");
    let head = &svg[..svg.find('>').expect("an svg tag")];
    let (width, height) = (num(head, "width"), num(head, "height"));
    let mut texts = Vec::new();
    let mut lines = Vec::new();
    let mut rest = svg;
    while let Some(at) = rest.find('<') {
        rest = &rest[at..];
        let end = rest.find('>').unwrap_or(rest.len() - 1);
        let tag = &rest[..end];
        if tag.starts_with("<text") {
            let close = rest.find("</text>").unwrap_or(end);
            let content = unescape(rest[end + 1..close].trim());
            let size = num(tag, "font-size");
            let (x, y) = (num(tag, "x"), num(tag, "y"));
            let w = text_width(&font, &content, size);
            // Along the text: from its anchor; across it: from the baseline plotters chose.
            let (a0, a1) = match attr(tag, "text-anchor") {
                Some("middle") => (-w / 2.0, w / 2.0),
                Some("end") => (-w, 0.0),
                _ => (0.0, w),
            };
            let (c0, c1) = match attr(tag, "dy") {
                Some("0.76em") => (0.0, size),
                Some("0.5ex") => (-size / 2.0, size / 2.0),
                _ => (-size, 0.0),
            };
            let transform = attr(tag, "transform").unwrap_or("");
            let rect = if transform.starts_with("rotate(270") {
                // Reads upwards: along the text is −y, across it +x.
                Rect { x0: x + c0, x1: x + c1, y0: y - a1, y1: y - a0 }
            } else if transform.starts_with("rotate(90") {
                Rect { x0: x - c1, x1: x - c0, y0: y + a0, y1: y + a1 }
            } else {
                Rect { x0: x + a0, x1: x + a1, y0: y + c0, y1: y + c1 }
            };
            let rotated = !transform.is_empty();
            texts.push(Text { content, rect, size, rotated });
        } else if tag.starts_with("<polyline") {
            let pts = attr(tag, "points").unwrap_or("");
            let pts: Vec<(f64, f64)> = pts
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            lines.push(pts);
        }
        rest = &rest[end.max(1)..];
    }
    Svg { width, height, texts, lines }
}

/// A legend sample's line: two points on one row, 9 to 24 px long.
fn is_sample(line: &[(f64, f64)]) -> bool {
    match line {
        [a, b] => a.1 == b.1 && (8.0..=25.0).contains(&(b.0 - a.0).abs()),
        _ => false,
    }
}

impl Svg {
    /// The legend entries: texts that start 8 px right of a sample line at their height (the
    /// sample and the text in one box).
    pub fn legend(&self) -> Vec<(Rect, &Text)> {
        let samples: Vec<&Vec<(f64, f64)>> = self.lines.iter().filter(|l| is_sample(l)).collect();
        let mut entries = Vec::new();
        for t in self.texts.iter().filter(|t| !t.rotated) {
            let mid = (t.rect.y0 + t.rect.y1) / 2.0;
            // The sample lines of this entry: on its row, ending at most 40 px left of its text
            // (a dashed sample is two lines), the nearest 8 px left of it.
            let own: Vec<&&Vec<(f64, f64)>> = samples
                .iter()
                .filter(|s| {
                    let end = s[0].0.max(s[1].0);
                    (s[0].1 - mid).abs() <= t.size && (0.0..=40.0).contains(&(t.rect.x0 - end))
                })
                .collect();
            let next = own.iter().any(|s| (t.rect.x0 - s[0].0.max(s[1].0) - 8.0).abs() <= 1.5);
            if next {
                let start = own.iter().map(|s| s[0].0.min(s[1].0)).fold(t.rect.x0, f64::min);
                entries.push((Rect { x0: start, ..t.rect }, t));
            }
        }
        entries
    }

    /// Every problem found: a text outside the canvas, two texts over each other, a legend
    /// entry over a data line, an expected text missing. Empty when the figure reads.
    pub fn problems(&self, expected: &[&str]) -> Vec<String> {
        let mut out = Vec::new();
        for t in &self.texts {
            let r = t.rect.inset(0.15);
            if r.x0 < -1.0 || r.y0 < -1.0 || r.x1 > self.width + 1.0 || r.y1 > self.height + 1.0 {
                out.push(format!(
                    "`{}` leaves the {}×{} canvas: {r:?}",
                    t.content, self.width, self.height
                ));
            }
        }
        let shown: Vec<&Text> =
            self.texts.iter().filter(|t| !t.content.trim().is_empty()).collect();
        for (i, a) in shown.iter().enumerate() {
            for b in &shown[i + 1..] {
                if a.rect.inset(0.2).overlaps(&b.rect.inset(0.2)) {
                    out.push(format!(
                        "`{}` and `{}` overprint ({:?}, {:?})",
                        a.content, b.content, a.rect, b.rect
                    ));
                }
            }
        }
        for (rect, t) in self.legend() {
            let data = self.lines.iter().filter(|l| !is_sample(l));
            let inner = rect.inset(0.15);
            for line in data {
                if line.windows(2).any(|w| inner.crossed_by(w[0], w[1])) {
                    out.push(format!(
                        "legend entry `{}` ({rect:?}) lies over a data line ({} points from {:?})",
                        t.content,
                        line.len(),
                        line.first()
                    ));
                    break;
                }
            }
        }
        for e in expected {
            if !self.texts.iter().any(|t| t.content.contains(e)) {
                out.push(format!("no text `{e}`"));
            }
        }
        out
    }
}

/// The width and height of a PNG file, from its header.
pub fn png_size(path: &std::path::Path) -> (u32, u32) {
    let reader = png::Decoder::new(std::fs::File::open(path).unwrap()).read_info().unwrap();
    let info = reader.info();
    (info.width, info.height)
}

/// Checks the figure `name` (`DIR/name.svg` and `DIR/name.png`): the PNG the size of the SVG, at
/// least `min` pixels each way, the `expected` texts present, and no layout problem. Returns
/// the parsed SVG for further checks.
pub fn check(dir: &std::path::Path, name: &str, min: (u32, u32), expected: &[&str]) -> Svg {
    let svg = parse(&std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap());
    let (w, h) = png_size(&dir.join(format!("{name}.png")));
    assert_eq!((w as f64, h as f64), (svg.width, svg.height), "{name}: PNG and SVG sizes");
    assert!(w >= min.0 && h >= min.1, "{name}: {w}×{h}, smaller than {min:?}");
    let problems = svg.problems(expected);
    assert!(problems.is_empty(), "{name}:\n  {}", problems.join("\n  "));
    svg
}

/// The checks find each problem they look for, in a hand-made SVG.
#[test]
fn the_checks_find_what_they_look_for() {
    let svg = parse(
        r#"<svg width="300" height="100" viewBox="0 0 300 100" xmlns="http://www.w3.org/2000/svg">
<polyline fill="none" points="10,50 150,52 290,50 "/>
<polyline fill="none" points="100,50 124,50 "/>
<text x="132" y="45" dy="0.76em" text-anchor="start" font-size="10">SEA</text>
<polyline fill="none" points="100,90 124,90 "/>
<text x="132" y="85" dy="0.76em" text-anchor="start" font-size="10">C-SEA</text>
<text x="260" y="5" dy="0.76em" text-anchor="start" font-size="10">a clipped title</text>
<text x="10" y="20" dy="0.76em" text-anchor="start" font-size="10">one</text>
<text x="14" y="21" dy="0.76em" text-anchor="start" font-size="10">two</text>
</svg>"#,
    );
    assert_eq!(svg.legend().len(), 2, "{:?}", svg.legend());
    let p = svg.problems(&["C-SEA", "absent"]);
    let has = |w: &str| p.iter().any(|q| q.contains(w));
    assert!(has("legend entry `SEA`") && !has("legend entry `C-SEA`"), "{p:?}");
    assert!(has("`a clipped title` leaves"), "{p:?}");
    assert!(has("`one` and `two` overprint"), "{p:?}");
    assert!(has("no text `absent`") && !has("no text `C-SEA`"), "{p:?}");
    assert_eq!(p.len(), 4, "{p:?}");
}
