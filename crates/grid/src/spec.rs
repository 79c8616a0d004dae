//! Sweep files: TOML that names a sweep, sets base parameters and lists the axes of its grid.
//!
//! ```toml
//! name = "fig5"
//! description = "Fig. 5: v_max over motor moving mass x damping"
//! [base]                  # any parameter; overrides the model defaults for every design
//! horizon = 0.2
//! [axes]                  # Cartesian product, in this order; the last axis varies fastest
//! transmission = { values = ["cvt", "sea"] }
//! m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 50 }
//! km = { spacing = "geometric", from = 0.01, to = 5.0, points = 49, include_zero = true }
//! ```
//!
//! A `[derived]` table gives parameters as expressions of others, evaluated per design after
//! `[base]` and the axes (e.g. the paper's design criteria following the stroke:
//! `spring_k = "2 * body_mass * gravity * 1.0 / stroke^2"`).
//!
//! [`Spec::parse`] checks everything before a run starts, down to validating every design of the
//! grid against the model; each error names the file, line, key, value and what is allowed.

use std::ops::Range;

use csea_dynamics::{ParamError, ParamName, ParamValue, Params};
use indexmap::IndexMap;
use rayon::prelude::*;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use toml::Spanned;

use crate::designs::{DesignsRef, DesignsTable};
use crate::error::{Ctx, SpecError};
use crate::grid::{Axis, Derived, DerivedError, Grid, Spacing, axis_points};
use crate::sample::SampleSpec;
use crate::variables::{Declared, Name, Variable};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    #[serde(default)]
    base: IndexMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    axes: IndexMap<Spanned<String>, Spanned<RawAxis>>,
    #[serde(default)]
    derived: IndexMap<Spanned<String>, Spanned<String>>,
    sample: Option<Spanned<IndexMap<Spanned<String>, Spanned<toml::Value>>>>,
    designs: Option<Spanned<RawDesigns>>,
    #[serde(default)]
    variables: IndexMap<Spanned<String>, Spanned<RawVariable>>,
    /// The outcome columns the results store (all by default).
    outcomes: Option<Spanned<Vec<Spanned<String>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVariable {
    unit: Spanned<String>,
    about: Spanned<String>,
    value: Option<Spanned<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDesigns {
    /// The designs table (CSV or parquet), relative to the sweep file's directory.
    file: Spanned<String>,
    /// Text columns of the table that name its rows (e.g. `motor`), kept in the results.
    #[serde(default)]
    text: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    values: Option<Vec<Spanned<toml::Value>>>,
    spacing: Option<Spanned<String>>,
    from: Option<Spanned<f64>>,
    to: Option<Spanned<f64>>,
    points: Option<Spanned<i64>>,
    include_zero: Option<Spanned<bool>>,
}

/// A parsed, fully validated sweep.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The file it was read from, as given.
    pub file: String,
    /// The sweep's name (default output `results/<name>.parquet`).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The file's text, stored with the results.
    pub text: String,
    /// SHA-256 of the text, hex: the identity checked on resume and merge.
    pub sha256: String,
    /// The `[sample]` table, if the sweep samples parameters.
    pub sample: Option<SampleSpec>,
    /// The designs table (`[designs]`), if the sweep's designs are a table's rows.
    pub designs: Option<DesignsRef>,
    /// The designs (private: every design in it has been validated).
    grid: Grid,
}

/// Largest grid a spec may describe (2^53 designs: ids stay exact as f64 in every reader).
pub const MAX_DESIGNS: u64 = 1 << 53;

/// Points one ranged axis may have.
pub const MAX_POINTS: i64 = 100_000_000;

/// Renders a TOML value for a message.
fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("\"{s}\""),
        other => other.to_string(),
    }
}

fn param_value(
    ctx: &Ctx,
    name: Name,
    key: &str,
    v: &Spanned<toml::Value>,
) -> Result<ParamValue, SpecError> {
    let bad = |allowed: &str| {
        ctx.err(
            Some(&v.span()),
            key,
            format!("{} is not allowed: expected {allowed}", show(v.get_ref())),
        )
    };
    match (name.is_numeric(), v.get_ref()) {
        (true, toml::Value::Float(x)) => Ok(ParamValue::Number(*x)),
        (true, toml::Value::Integer(i)) => Ok(ParamValue::Number(*i as f64)),
        (true, _) => Err(bad(&format!("a number in {}", name.unit()))),
        (false, toml::Value::String(s)) => name
            .param()
            .and_then(|p| p.parse_value(s).ok())
            .ok_or_else(|| bad(&quoted_choices(name))),
        (false, _) => Err(bad(&quoted_choices(name))),
    }
}

/// `"cvt" or "sea"`: a choice parameter's values as TOML strings.
fn quoted_choices(name: Name) -> String {
    let choices = name.param().map_or(&[][..], |p| p.choices());
    choices.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(" or ")
}

fn parse_name(ctx: &Ctx, key: &Spanned<String>, section: &str) -> Result<ParamName, SpecError> {
    ParamName::parse(key.get_ref()).map_err(|_| {
        ctx.err(
            Some(&key.span()),
            &format!("{section}.{}", key.get_ref()),
            format!("unknown parameter; the parameters are: {}", ParamName::known_list()),
        )
    })
}

fn parse_axis(ctx: &Ctx, name: Name, raw: &Spanned<RawAxis>) -> Result<Vec<ParamValue>, SpecError> {
    let key = format!("axes.{name}");
    let span = raw.span();
    let a = raw.get_ref();
    let ranged = a.spacing.is_some() || a.from.is_some() || a.to.is_some() || a.points.is_some();
    if let Some(values) = &a.values {
        if ranged || a.include_zero.is_some() {
            return Err(ctx.err(
                Some(&span),
                &key,
                "give either `values = [...]` or `spacing`, `from`, `to`, `points` (with optional \
                 `include_zero`), not both"
                    .to_string(),
            ));
        }
        if values.is_empty() {
            return Err(ctx.err(
                Some(&span),
                &format!("{key}.values"),
                "[] is not allowed: give at least one value".to_string(),
            ));
        }
        return values
            .iter()
            .map(|v| param_value(ctx, name, &format!("{key}.values"), v))
            .collect();
    }
    if !name.is_numeric() {
        return Err(ctx.err(
            Some(&span),
            &key,
            format!("a `{name}` axis takes `values = [...]` with {}", quoted_choices(name)),
        ));
    }
    let missing = |field: &str| {
        ctx.err(
            Some(&span),
            &format!("{key}.{field}"),
            "missing: a ranged axis needs `spacing` (\"linear\" or \"geometric\"), `from`, `to` \
             and `points`; or give `values = [...]`"
                .to_string(),
        )
    };
    let spacing = a.spacing.as_ref().ok_or_else(|| missing("spacing"))?;
    let from = a.from.as_ref().ok_or_else(|| missing("from"))?;
    let to = a.to.as_ref().ok_or_else(|| missing("to"))?;
    let points = a.points.as_ref().ok_or_else(|| missing("points"))?;
    let (spacing_kind, n, lo, hi) = check_range(ctx, &key, spacing, from, to, points)?;
    let mut values: Vec<ParamValue> = Vec::with_capacity(n as usize + 1);
    if a.include_zero.as_ref().is_some_and(|z| *z.get_ref()) {
        if lo <= 0.0 {
            return Err(ctx.err(
                a.include_zero.as_ref().map(|z| z.span()).as_ref(),
                &format!("{key}.include_zero"),
                format!("true is not allowed with from = {lo}: 0 must come before the first point"),
            ));
        }
        values.push(ParamValue::Number(0.0));
    }
    values
        .extend(axis_points(spacing_kind, lo, hi, n as usize).into_iter().map(ParamValue::Number));
    Ok(values)
}

/// A ranged axis's `spacing`, `points`, `from` and `to`, each checked: a known spacing, 1 to
/// [`MAX_POINTS`] points, finite bounds in order (one point only where they are equal), and
/// bounds above 0 for a geometric axis.
fn check_range(
    ctx: &Ctx,
    key: &str,
    spacing: &Spanned<String>,
    from: &Spanned<f64>,
    to: &Spanned<f64>,
    points: &Spanned<i64>,
) -> Result<(Spacing, i64, f64, f64), SpecError> {
    let spacing_kind = match spacing.get_ref().as_str() {
        "linear" => Spacing::Linear,
        "geometric" => Spacing::Geometric,
        other => {
            return Err(ctx.err(
                Some(&spacing.span()),
                &format!("{key}.spacing"),
                format!("\"{other}\" is not allowed: expected \"linear\" or \"geometric\""),
            ));
        }
    };
    let n = *points.get_ref();
    if !(1..=MAX_POINTS).contains(&n) {
        return Err(ctx.err(
            Some(&points.span()),
            &format!("{key}.points"),
            format!("{n} is not allowed: expected an integer from 1 to {MAX_POINTS}"),
        ));
    }
    let (lo, hi) = (*from.get_ref(), *to.get_ref());
    for (field, v) in [("from", from), ("to", to)] {
        if !v.get_ref().is_finite() {
            return Err(ctx.err(
                Some(&v.span()),
                &format!("{key}.{field}"),
                format!("{} is not allowed: expected a finite number", v.get_ref()),
            ));
        }
    }
    if lo > hi {
        return Err(ctx.err(
            Some(&from.span()),
            &format!("{key}.from"),
            format!("{lo} is not allowed: `from` must be <= `to` = {hi}"),
        ));
    }
    if n == 1 && lo != hi {
        return Err(ctx.err(
            Some(&points.span()),
            &format!("{key}.points"),
            format!("1 is not allowed with from = {lo} != to = {hi}: use at least 2 points, or from = to"),
        ));
    }
    if spacing_kind == Spacing::Geometric {
        for (field, v) in [("from", from), ("to", to)] {
            if *v.get_ref() <= 0.0 {
                return Err(ctx.err(
                    Some(&v.span()),
                    &format!("{key}.{field}"),
                    format!(
                        "{} is not allowed: a geometric axis needs bounds > 0 (use include_zero = true \
                         to put 0 in front)",
                        v.get_ref()
                    ),
                ));
            }
        }
    }
    Ok((spacing_kind, n, lo, hi))
}

impl Spec {
    /// The grid of designs, every one of which the model accepts.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Parses and validates a sweep file's `text`; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Spec, SpecError> {
        Spec::parse_with(file, text, None)
    }

    /// The `[designs] file = …` a sweep file's text names, if any (relative to the sweep file's
    /// directory): what a reader must read and pass to [`Spec::parse_with`].
    pub fn designs_file(text: &str) -> Option<String> {
        let doc: toml::Table = toml::from_str(text).ok()?;
        doc.get("designs")?.get("file")?.as_str().map(str::to_string)
    }

    /// Parses and validates a sweep file's `text` whose `[designs]` table was read as `designs`
    /// (`None` for a sweep without one).
    pub fn parse_with(
        file: &str,
        text: &str,
        designs: Option<DesignsTable>,
    ) -> Result<Spec, SpecError> {
        let ctx = Ctx { file, text };
        let raw: RawSpec = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| ctx.line(&s));
            let snippet = e
                .span()
                .and_then(|s| text.lines().nth(ctx.line(&s) - 1))
                .map(|l| format!(" (in `{}`)", l.trim()))
                .unwrap_or_default();
            SpecError {
                file: file.to_string(),
                line,
                key: None,
                message: format!("{}{snippet}", e.message().trim()),
            }
        })?;

        let name = raw.name.get_ref();
        if name.is_empty()
            || !name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
            || name.starts_with('.')
        {
            return Err(ctx.err(
                Some(&raw.name.span()),
                "name",
                format!(
                    "\"{name}\" is not allowed: expected letters, digits, `_`, `-` or `.`, not \
                     starting with `.` (it names the output file)"
                ),
            ));
        }

        let declared = parse_variables(&ctx, &raw)?;
        let variables: Vec<&'static Variable> = declared.iter().map(|d| d.var).collect();
        // Where each parameter was set, for errors found later in whole designs.
        let mut source: Vec<(Name, Range<usize>, String)> = Vec::new();
        let (base, axes) = parse_base_and_axes(&ctx, &raw, &variables, &mut source)?;
        let derived = parse_derived(&ctx, &raw, &variables, &mut source)?;
        let too_many = |key: &str| SpecError {
            file: file.to_string(),
            line: None,
            key: Some(key.to_string()),
            message: format!("`{key}`: the sweep has more than {MAX_DESIGNS} designs"),
        };
        let grid = Grid::new(base, axes)
            .filter(|g| g.len() <= MAX_DESIGNS)
            .ok_or_else(|| too_many("axes"))?;
        let grid = grid.with_derived(derived).with_variables(declared);
        let (grid, sample) = with_sample(&ctx, &raw, grid, &variables, &mut source)?;
        let (grid, designs) = with_designs(&ctx, &raw, grid, designs, &variables)?;
        check_variables(&ctx, &raw, &grid)?;
        let grid = match &raw.outcomes {
            Some(list) => grid.with_outcomes(parse_outcomes(&ctx, list)?),
            None => grid,
        };

        let table = designs.as_ref().map(|(t, _)| t.reference.clone());
        check_designs(&ctx, &grid, &source, designs)?;
        // A designs sweep is its text and its table: the identity resume and merge check.
        let sha256 = match &table {
            None => sha256_hex(text.as_bytes()),
            Some(t) => sha256_hex(format!("{text}\0designs sha256 {}", t.sha256).as_bytes()),
        };
        Ok(Spec {
            file: file.to_string(),
            name: name.clone(),
            description: raw.description,
            text: text.to_string(),
            sha256,
            sample,
            designs: table,
            grid,
        })
    }

    /// The same sweep with other point counts on ranged axes (e.g. a coarser or finer grid for a
    /// resolution study). The text is rewritten and parsed again, so every check applies.
    pub fn with_axis_points(&self, changes: &[(ParamName, usize)]) -> Result<Spec, SpecError> {
        let file = format!("{} (resampled)", self.file);
        let err = |key: String, message: String| SpecError {
            file: file.clone(),
            line: None,
            key: Some(key),
            message,
        };
        let mut doc: toml::Table =
            toml::from_str(&self.text).map_err(|e| err("".into(), e.message().to_string()))?;
        for &(name, points) in changes {
            let key = format!("axes.{name}.points");
            let axis = doc
                .get_mut("axes")
                .and_then(|a| a.get_mut(name.as_str()))
                .and_then(|a| a.as_table_mut())
                .filter(|a| a.contains_key("points"))
                .ok_or_else(|| {
                    err(key.clone(), format!("`{key}`: not a ranged axis of this sweep"))
                })?;
            axis.insert("points".into(), toml::Value::Integer(points as i64));
        }
        let text = toml::to_string(&doc).map_err(|e| err("".into(), e.to_string()))?;
        Spec::parse(&file, &text)
    }

    /// The same sweep with `[base]` entries set (replacing any there), e.g. another integrator.
    pub fn with_base(&self, changes: &[(ParamName, ParamValue)]) -> Result<Spec, SpecError> {
        let file = format!("{} (modified)", self.file);
        let err =
            |message: String| SpecError { file: file.clone(), line: None, key: None, message };
        let mut doc: toml::Table =
            toml::from_str(&self.text).map_err(|e| err(e.message().to_string()))?;
        let base = doc
            .entry("base")
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| err("`base` is not a table".into()))?;
        for (name, value) in changes {
            let v = match value {
                ParamValue::Number(x) => toml::Value::Float(*x),
                other => toml::Value::String(other.text().unwrap_or_default().to_string()),
            };
            base.insert(name.as_str().to_string(), v);
        }
        let text = toml::to_string(&doc).map_err(|e| err(e.to_string()))?;
        Spec::parse(&file, &text)
    }

    /// Reads and parses a sweep file.
    pub fn read(path: &std::path::Path) -> Result<Spec, SpecError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SpecError {
            file: file.clone(),
            line: None,
            key: None,
            message: format!("cannot read the sweep file: {e}"),
        })?;
        Spec::parse(&file, &text)
    }
}

/// `[base]` and `[axes]`: each key a parameter (or, on an axis, a declared variable), set once.
fn parse_base_and_axes(
    ctx: &Ctx,
    raw: &RawSpec,
    variables: &[&'static Variable],
    source: &mut Vec<(Name, Range<usize>, String)>,
) -> Result<(Params, Vec<Axis>), SpecError> {
    let variable = |key: &Spanned<String>| variables.iter().find(|v| v.name == *key.get_ref());
    let mut base = Params::default();
    for (key, value) in &raw.base {
        if variable(key).is_some() {
            return Err(ctx.err(
                Some(&key.span()),
                &format!("base.{}", key.get_ref()),
                "is a variable, not a parameter: give its value in [variables] (`value = …`)"
                    .to_string(),
            ));
        }
        let pname = parse_name(ctx, key, "base")?;
        let path = format!("base.{pname}");
        let v = param_value(ctx, pname.into(), &path, value)?;
        base.set(pname, v).map_err(|e| ctx.err(Some(&value.span()), &path, e.to_string()))?;
        source.push((pname.into(), key.span(), path));
    }
    let mut axes = Vec::new();
    for (key, raw_axis) in &raw.axes {
        let name = match variable(key) {
            Some(&v) => Name::Var(v),
            None => Name::Param(parse_name(ctx, key, "axes")?),
        };
        if raw.base.keys().any(|k| k.get_ref() == key.get_ref()) {
            return Err(ctx.err(
                Some(&key.span()),
                &format!("axes.{name}"),
                "is also set in [base]: set it in one place".to_string(),
            ));
        }
        let values = parse_axis(ctx, name, raw_axis)?;
        source.push((name, key.span(), format!("axes.{name}")));
        axes.push(Axis { name, values });
    }
    Ok((base, axes))
}

/// Every design of `grid` must be one the model accepts: finds one that is not, without visiting
/// every design where the rules allow (see `first_invalid`, `sample_invalid`); derived
/// parameters depend on the axes in ways no group captures, so with them every design is checked.
fn check_designs(
    ctx: &Ctx,
    grid: &Grid,
    source: &[(Name, Range<usize>, String)],
    designs: Option<Designs>,
) -> Result<(), SpecError> {
    let invalid = match (grid.derived().is_empty(), grid.sample()) {
        (true, None) => first_invalid(grid),
        (true, Some(s)) if !s.names().iter().any(|&n| is_coupled(n)) => sample_invalid(grid),
        _ => (0..grid.len()).into_par_iter().find_first(|&id| design_bad(grid, id)),
    };
    // Of a cell that is not a value and a design the model refuses, the one earlier in the file.
    let row = |id: u64| (id / grid.axes_len()) as usize;
    match (invalid, designs) {
        (Some(id), Some((_, Some((bad, e))))) if bad <= row(id) => Err(e),
        (None, Some((_, Some((_, e))))) => Err(e),
        (Some(id), Some((t, _))) => Err(designs_error(&t, grid, id)),
        (Some(id), None) => Err(design_error(ctx, grid, source, id)),
        (None, _) => Ok(()),
    }
}

/// The `[sample]` table, if any, parsed and drawn into the grid (its rows the slowest digit).
fn with_sample(
    ctx: &Ctx,
    raw: &RawSpec,
    grid: Grid,
    variables: &[&'static Variable],
    source: &mut Vec<(Name, Range<usize>, String)>,
) -> Result<(Grid, Option<SampleSpec>), SpecError> {
    let Some(table) = &raw.sample else {
        return Ok((grid, None));
    };
    let elsewhere = |name: &str| -> Option<&'static str> {
        if raw.base.keys().any(|k| k.get_ref() == name) {
            Some("base")
        } else if raw.axes.keys().any(|k| k.get_ref() == name) {
            Some("axes")
        } else if raw.derived.keys().any(|k| k.get_ref() == name) {
            Some("derived")
        } else {
            None
        }
    };
    let spec =
        crate::sample::parse(ctx, table.get_ref(), table.span(), &elsewhere, variables, source)?;
    if (spec.rows() as u128) * (grid.len() as u128) > MAX_DESIGNS as u128 {
        return Err(too_many(ctx.file, "sample"));
    }
    let drawn = spec.draw().map_err(|e| ctx.err(Some(&table.span()), "sample", e.to_string()))?;
    let grid = grid.with_sample(drawn).ok_or_else(|| too_many(ctx.file, "sample"))?;
    Ok((grid, Some(spec)))
}

/// The `[designs]` table, if any, as read (`designs`), crossed with the axes as a sample is.
/// A designs table and its earliest cell that is not a value of its kind (row, error).
type Designs = (DesignsTable, crate::designs::Unparsed);

fn with_designs(
    ctx: &Ctx,
    raw: &RawSpec,
    grid: Grid,
    designs: Option<DesignsTable>,
    variables: &[&'static Variable],
) -> Result<(Grid, Option<Designs>), SpecError> {
    let (raw_designs, table) = match (&raw.designs, designs) {
        (None, None) => return Ok((grid, None)),
        (None, Some(t)) => {
            return Err(ctx.err(
                None,
                "designs",
                format!(
                    "a designs table ({}) was given, but the sweep file has no [designs]",
                    t.reference.file
                ),
            ));
        }
        (Some(d), None) => {
            return Err(ctx.err(
                Some(&d.span()),
                "designs.file",
                format!(
                    "\"{}\" was not read: a sweep with [designs] is read with its table",
                    d.get_ref().file.get_ref()
                ),
            ));
        }
        (Some(d), Some(t)) => (d, t),
    };
    if raw.sample.is_some() {
        return Err(ctx.err(
            Some(&raw_designs.span()),
            "designs",
            "and [sample] both give the designs: give one of them".into(),
        ));
    }
    for column in &table.reference.columns {
        let tables = [
            ("base", raw.base.keys().any(|k| k.get_ref() == column)),
            ("axes", raw.axes.keys().any(|k| k.get_ref() == column)),
            ("derived", raw.derived.keys().any(|k| k.get_ref() == column)),
        ];
        if let Some((t, _)) = tables.iter().find(|(_, found)| *found) {
            return Err(SpecError {
                file: table.reference.file.clone(),
                line: table.lines.as_ref().map(|_| 1),
                key: Some(column.clone()),
                message: format!(
                    "column `{column}` is also set in [{t}] of {}: set it in one place",
                    ctx.file
                ),
            });
        }
    }
    let (rows, labels, unparsed) = table.resolve(variables, &raw_designs.get_ref().text)?;
    if (rows.rows() as u128) * (grid.len() as u128) > MAX_DESIGNS as u128 {
        return Err(too_many(ctx.file, "designs"));
    }
    let grid = grid.with_sample(rows).ok_or_else(|| too_many(ctx.file, "designs"))?;
    let grid = match labels {
        Some(l) => grid.with_labels(l),
        None => grid,
    };
    Ok((grid, Some((table, unparsed))))
}

/// Design `id` of a designs sweep that the model refuses: the row and, where the rule broken is
/// one column's, that column, in the designs file's terms.
fn designs_error(t: &DesignsTable, grid: &Grid, id: u64) -> SpecError {
    let row = id / grid.axes_len();
    let p = grid.params(id);
    let (why, column) = match p.validate() {
        Err(e) => {
            let column = e.parameter().filter(|n| t.reference.columns.iter().any(|c| c == n));
            (e.to_string(), column.map(|c| format!(", column `{c}`")).unwrap_or_default())
        }
        Ok(_) => {
            let steps = format!("horizon/dt = {:.3e}", p.horizon / p.dt);
            (format!("more than {MAX_STEPS:e} Euler steps ({steps})"), String::new())
        }
    };
    let axes: Vec<String> = grid
        .axes()
        .iter()
        .map(|a| format!("{} = {}", a.name, value_at(grid, id, a.name)))
        .collect();
    let with = if axes.is_empty() { String::new() } else { format!(" (with {})", axes.join(", ")) };
    SpecError {
        file: t.reference.file.clone(),
        line: t.lines.as_ref().map(|l| l[row as usize] as usize),
        key: None,
        message: format!("{}{column}{with}: {why}", t.at(row)),
    }
}

/// A sweep of more than [`MAX_DESIGNS`] designs, found at `key`.
fn too_many(file: &str, key: &str) -> SpecError {
    SpecError {
        file: file.to_string(),
        line: None,
        key: Some(key.to_string()),
        message: format!("`{key}`: the sweep has more than {MAX_DESIGNS} designs"),
    }
}

/// The `[derived]` table: each entry a numeric parameter given as an expression of other
/// numeric parameters, none of them also in `[base]` or `[axes]`, in an order of evaluation where
/// each reads only what is known before it. Unknown names and cycles are refused, naming the
/// expression.
fn parse_derived(
    ctx: &Ctx,
    raw: &RawSpec,
    variables: &[&'static Variable],
    source: &mut Vec<(Name, Range<usize>, String)>,
) -> Result<Vec<Derived>, SpecError> {
    let mut parsed: Vec<(Derived, Range<usize>)> = Vec::new();
    for (key, text) in &raw.derived {
        let pname = parse_name(ctx, key, "derived")?;
        let path = format!("derived.{pname}");
        let at = Some(&key.span());
        let sampled = raw
            .sample
            .as_ref()
            .is_some_and(|t| t.get_ref().keys().any(|k| k.get_ref() == key.get_ref()));
        let elsewhere = [("base", raw.base.keys().any(|k| k.get_ref() == key.get_ref()))]
            .into_iter()
            .chain([("axes", raw.axes.keys().any(|k| k.get_ref() == key.get_ref()))])
            .chain([("sample", sampled)]);
        for (table, found) in elsewhere {
            if found {
                return Err(ctx.err(
                    at,
                    &path,
                    format!("is also set in [{table}]: set it in one place"),
                ));
            }
        }
        if !pname.is_numeric() {
            return Err(ctx.err(
                at,
                &path,
                format!("{pname} is a choice, not a number: set it in [base] or [axes]"),
            ));
        }
        let d = Derived::parse(pname, text.get_ref(), variables).map_err(|e| {
            let why = match e {
                DerivedError::Syntax(m) => format!("is not an expression ({m})"),
                DerivedError::Unknown { name } => format!(
                    "reads `{name}`, which is not a numeric parameter nor a variable declared in \
                     [variables]; the numeric parameters are: {}",
                    crate::variables::numeric_parameters()
                ),
            };
            ctx.err(Some(&text.span()), &path, format!("\"{}\" {why}", text.get_ref()))
        })?;
        source.push((pname.into(), key.span(), path));
        parsed.push((d, text.span()));
    }
    // Kahn's order: a derived parameter is ready once every derived one it reads is placed.
    let mut order: Vec<Derived> = Vec::new();
    while !parsed.is_empty() {
        let ready = parsed
            .iter()
            .position(|(d, _)| d.reads().iter().all(|r| !parsed.iter().any(|(o, _)| *r == o.name)));
        match ready {
            Some(i) => order.push(parsed.remove(i).0),
            None => {
                let names: Vec<String> =
                    parsed.iter().map(|(d, _)| format!("{} = \"{}\"", d.name, d.text)).collect();
                let (d, span) = &parsed[0];
                return Err(ctx.err(
                    Some(span),
                    &format!("derived.{}", d.name),
                    format!(
                        "the expressions read each other in a circle: {}; each derived parameter \
                         may read [base], [axes] and derived parameters that do not read it",
                        names.join(", ")
                    ),
                ));
            }
        }
    }
    Ok(order)
}

/// Whether design `id` of `grid` is one the model refuses (or of too many Euler steps).
fn design_bad(grid: &Grid, id: u64) -> bool {
    let p = grid.params(id);
    p.validate().is_err()
        || (p.integrator == csea_dynamics::Integrator::Euler && p.horizon / p.dt > MAX_STEPS)
}

/// The parameters whose validity depends on each other (`Params::validate`'s rules that involve
/// more than one parameter): the CVT's gear ratio (eq. 2, or a `knots` profile) over the stroke,
/// and the step count.
fn coupled() -> [Vec<ParamName>; 2] {
    let cvt = [
        ParamName::Transmission,
        ParamName::G0,
        ParamName::R,
        ParamName::Stroke,
        ParamName::Profile,
        ParamName::Knots,
    ];
    [
        cvt.into_iter().chain(csea_dynamics::GEAR_RATIOS).collect(),
        vec![ParamName::Dt, ParamName::Horizon, ParamName::Integrator],
    ]
}

/// Most Euler steps one design of a sweep may take (horizon/dt): beyond, a sweep would silently
/// start a job of weeks; refused with the number.
pub const MAX_STEPS: f64 = 1e9;

/// A design of `grid` that the model does not accept, found without an O(designs) pass: every
/// value of each axis whose checks stand alone, then every combination of the axes of each coupled
/// group (other axes at their first value). A design is valid iff all of these are, since every
/// rule of `Params::validate` involves a single parameter or one of the groups alone. Euler
/// designs of more than [`MAX_STEPS`] steps count as invalid.
fn first_invalid(grid: &Grid) -> Option<u64> {
    let axes = grid.axes();
    let lens: Vec<u64> = axes.iter().map(|a| a.values.len() as u64).collect();
    let strides: Vec<u64> =
        (0..axes.len()).map(|k| lens[k + 1..].iter().product::<u64>()).collect();
    let bad = |id: u64| design_bad(grid, id);
    let groups = coupled();
    let coupled = |k: usize| is_coupled(axes[k].name);
    for k in (0..axes.len()).filter(|&k| !coupled(k)) {
        if let Some(i) = (0..lens[k]).find(|&i| bad(i * strides[k])) {
            return Some(i * strides[k]);
        }
    }
    for group in &groups {
        let members: Vec<usize> = (0..axes.len())
            .filter(|&k| axes[k].name.param().is_some_and(|p| group.contains(&p)))
            .collect();
        let n: u64 = members.iter().map(|&k| lens[k]).product();
        let id_of = |mut c: u64| {
            let mut id = 0;
            for &k in members.iter().rev() {
                id += (c % lens[k]) * strides[k];
                c /= lens[k];
            }
            id
        };
        if let Some(c) = (0..n).into_par_iter().find_first(|&c| bad(id_of(c))) {
            return Some(id_of(c));
        }
    }
    None
}

/// A design of a sampled `grid` that the model does not accept, where no sampled parameter is in
/// a coupled group and none is derived: a sampled value's rules read it alone, so each row is
/// checked at the first axis combination, and the axes by [`first_invalid`] at the first row.
fn sample_invalid(grid: &Grid) -> Option<u64> {
    let per = grid.axes_len();
    let rows = grid.len() / per;
    let row = (0..rows).into_par_iter().find_first(|&r| design_bad(grid, r * per));
    row.map(|r| r * per).or_else(|| first_invalid(grid))
}

fn design_error(
    ctx: &Ctx,
    grid: &Grid,
    source: &[(Name, Range<usize>, String)],
    id: u64,
) -> SpecError {
    let p = grid.params(id);
    let err = match p.validate() {
        Err(e) => e,
        Ok(_) => ParamError::Invalid {
            name: "dt",
            value: p.dt.to_string(),
            allowed: format!(
                "at most {MAX_STEPS:e} Euler steps per design in a sweep: horizon/dt = {:.3e} \
                 (horizon {} s); give a larger dt, a shorter horizon, or integrator = \"adaptive\"",
                p.horizon / p.dt,
                p.horizon
            ),
        },
    };
    let err = &err;
    let sampled = grid.sample().map(|s| s.names().to_vec()).unwrap_or_default();
    let at: Vec<String> = sampled
        .iter()
        .chain(grid.axes().iter().map(|a| &a.name))
        .map(|&n| format!("{n} = {}", value_at(grid, id, n)))
        .collect();
    let design =
        if at.is_empty() { String::new() } else { format!(" in design {id} ({})", at.join(", ")) };
    let pname = err.parameter().and_then(|n| ParamName::parse(n).ok());
    if let Some((_, span, path)) = pname.and_then(|n| source.iter().find(|(s, _, _)| *s == n)) {
        return ctx.err(Some(span), path, format!("{err}{design}"));
    }
    // The parameter is a model default: point at what set the limit it broke.
    let related: &[ParamName] = match pname {
        Some(ParamName::R) => &[ParamName::G0, ParamName::Stroke],
        Some(ParamName::Dt) => &[ParamName::Horizon],
        _ => &[],
    };
    let default = " (the model default; set it in [base] or as an axis)";
    match related.iter().find_map(|n| source.iter().find(|(s, _, _)| s == n)) {
        Some((_, span, path)) => ctx.err(Some(span), path, format!("{err}{design}{default}")),
        None => SpecError {
            file: ctx.file.to_string(),
            line: None,
            key: pname.map(|n| n.as_str().to_string()),
            message: format!("{err}{design}{default}"),
        },
    }
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// Whether `name` is a parameter of one of the [`coupled`] groups.
fn is_coupled(name: Name) -> bool {
    name.param().is_some_and(|p| coupled().iter().any(|g| g.contains(&p)))
}

/// The value of `name` (a parameter or a variable) at design `id`.
fn value_at(grid: &Grid, id: u64, name: Name) -> ParamValue {
    match name {
        Name::Param(p) => grid.params(id).get(p),
        Name::Var(v) => {
            let at = grid.variables().iter().position(|d| std::ptr::eq(d.var, v));
            ParamValue::Number(at.map_or(f64::NAN, |i| grid.variable_values(id)[i]))
        }
    }
}

/// The `[variables]` table: each entry a name that is no parameter and no results column, a
/// plain identifier (an expression reads it), with a unit, a one-line meaning and optionally a
/// finite value.
fn parse_variables(ctx: &Ctx, raw: &RawSpec) -> Result<Vec<Declared>, SpecError> {
    let mut declared = Vec::new();
    for (key, v) in &raw.variables {
        let name = key.get_ref();
        let path = format!("variables.{name}");
        let at = Some(&key.span());
        if ParamName::parse(name).is_ok() {
            return Err(ctx.err(
                at,
                &path,
                format!(
                    "`{name}` is a model parameter: a variable may not shadow one (set it in \
                     [base], [axes] or [derived] instead)"
                ),
            ));
        }
        let reserved = csea_dynamics::OUTCOMES.iter().map(|c| c.name).chain(["design"]);
        let reserved = reserved.chain(csea_dynamics::COUNTS.iter().map(|c| c.0)).any(|r| r == name);
        if reserved {
            return Err(ctx.err(
                at,
                &path,
                format!("`{name}` is a column of every results table: choose another name"),
            ));
        }
        let identifier = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && exmex::parse::<f64>(name)
                .is_ok_and(|e| exmex::Express::var_names(&e) == [name.clone()]);
        if !identifier {
            return Err(ctx.err(
                at,
                &path,
                format!(
                    "\"{name}\" is not allowed: a variable's name is a letter followed by \
                     letters, digits or `_`, and not a function or constant of an expression \
                     (`sin`, `pi`, …)"
                ),
            ));
        }
        let raw = v.get_ref();
        for (field, text) in [("unit", &raw.unit), ("about", &raw.about)] {
            if text.get_ref().trim().is_empty() {
                return Err(ctx.err(
                    Some(&text.span()),
                    &format!("{path}.{field}"),
                    "\"\" is not allowed: give the variable's unit and a one-line meaning \
                     (`unit = \"V\", about = \"supply voltage\"`)"
                        .to_string(),
                ));
            }
        }
        let value = match &raw.value {
            None => None,
            Some(x) => {
                let number = match x.get_ref() {
                    toml::Value::Float(f) => Some(*f),
                    toml::Value::Integer(i) => Some(*i as f64),
                    _ => None,
                };
                Some(number.filter(|f| f.is_finite()).ok_or_else(|| {
                    ctx.err(
                        Some(&x.span()),
                        &format!("{path}.value"),
                        format!(
                            "{} is not allowed: expected a finite number in {}",
                            show(x.get_ref()),
                            raw.unit.get_ref()
                        ),
                    )
                })?)
            }
        };
        let var = Variable::declare(name, raw.unit.get_ref().trim(), raw.about.get_ref().trim());
        declared.push(Declared { var, value });
    }
    Ok(declared)
}

/// Every declared variable is read by a derived parameter (a variable nothing reads would be
/// stored but change no design: a typo) and, where read, has one value: its `value`, or an axis,
/// a sampled column or a designs table's column, not two of them.
fn check_variables(ctx: &Ctx, raw: &RawSpec, grid: &Grid) -> Result<(), SpecError> {
    for (d, (key, v)) in grid.variables().iter().zip(&raw.variables) {
        let path = format!("variables.{}", d.var.name);
        let name = Name::Var(d.var);
        if !grid.derived().iter().any(|x| x.reads().contains(&name)) {
            return Err(ctx.err(
                Some(&key.span()),
                &path,
                format!(
                    "no [derived] parameter reads `{}`: a variable is an input of a derived \
                     parameter's expression",
                    d.var.name
                ),
            ));
        }
        let set = if grid.is_axis(name) {
            Some("[axes]")
        } else if grid.is_sampled(name) {
            Some(match raw.designs.is_some() {
                true => "the designs table",
                false => "[sample]",
            })
        } else {
            None
        };
        match (d.value, set) {
            (Some(_), Some(elsewhere)) => {
                let span = v.get_ref().value.as_ref().map(|x| x.span());
                return Err(ctx.err(
                    span.as_ref(),
                    &format!("{path}.value"),
                    format!("`{}` is also set in {elsewhere}: set it in one place", d.var.name),
                ));
            }
            (None, None) => {
                return Err(ctx.err(
                    Some(&key.span()),
                    &path,
                    format!(
                        "`{}` has no value: give `value = …`, or make it an axis, a sampled \
                         parameter or a column of the designs table",
                        d.var.name
                    ),
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// `outcomes = [...]`: the outcome columns a results file stores, each an outcome, once; at least
/// one.
fn parse_outcomes(
    ctx: &Ctx,
    list: &Spanned<Vec<Spanned<String>>>,
) -> Result<Vec<usize>, SpecError> {
    let allowed = || {
        csea_dynamics::OUTCOMES
            .iter()
            .map(|c| format!("\"{}\"", c.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if list.get_ref().is_empty() {
        return Err(ctx.err(
            Some(&list.span()),
            "outcomes",
            format!("[] is not allowed: name at least one of {}", allowed()),
        ));
    }
    let mut indices = Vec::new();
    for (k, name) in list.get_ref().iter().enumerate() {
        let i = csea_dynamics::OUTCOMES.iter().position(|c| c.name == name.get_ref()).ok_or_else(
            || {
                ctx.err(
                    Some(&name.span()),
                    "outcomes",
                    format!(
                        "\"{}\" is not an outcome; the outcomes are: {}",
                        name.get_ref(),
                        allowed()
                    ),
                )
            },
        )?;
        if list.get_ref()[..k].iter().any(|n| n.get_ref() == name.get_ref()) {
            return Err(ctx.err(
                Some(&name.span()),
                "outcomes",
                format!("\"{}\" is named twice", name.get_ref()),
            ));
        }
        indices.push(i);
    }
    Ok(indices)
}
