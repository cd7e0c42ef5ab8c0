//! The generic `[plant]` + `[[uncertainty]]` format of docs/contracts.md#generic-format.

use super::error::closest_key;
use super::name::check_name;
use super::{Problem, ProblemError, TOP_LEVEL_KEYS};
use crate::plant::{
    DimensionError, Plant, PlantDirection, UncertainParameter, UncertainPlant, MAX_PARAMETERS,
};
use crate::sim::SimSpec;
use crate::twip::TwipSection;
use nalgebra::DMatrix;
use toml::{Table, Value};

const PLANT_KEYS: &[&str] = &["A", "B1", "B2", "C1", "D11", "D12", "C2", "D22"];
const UNCERTAINTY_KEYS: &[&str] = &[
    "name", "range", "A", "B1", "B2", "C1", "D11", "D12", "C2", "D22",
];
const REGION_KEYS: &[&str] = &[
    "shape",
    "max_real",
    "center",
    "radius",
    "angle_deg",
    "max_imag",
];

/// Context for messages: the file name.
pub(super) struct Ctx<'a> {
    pub file: &'a str,
}

impl Ctx<'_> {
    pub fn invalid(&self, field: &str, expected: &str, found: impl Into<String>) -> ProblemError {
        ProblemError::Invalid {
            file: self.file.to_string(),
            field: field.to_string(),
            expected: expected.to_string(),
            found: found.into(),
        }
    }

    pub fn missing(&self, field: &str, expected: &str) -> ProblemError {
        ProblemError::Missing {
            file: self.file.to_string(),
            field: field.to_string(),
            expected: expected.to_string(),
        }
    }

    /// A section whose own validation failed; the section's message names the field.
    pub fn invalid_section(&self, section: &str, e: impl std::fmt::Display) -> ProblemError {
        ProblemError::Section {
            file: self.file.to_string(),
            section: section.to_string(),
            message: e.to_string(),
        }
    }

    /// Rejects keys of `table` not in `allowed`, with a did-you-mean hint.
    pub fn check_keys(
        &self,
        table: &Table,
        prefix: &str,
        allowed: &[&str],
    ) -> Result<(), ProblemError> {
        for key in table.keys() {
            if !allowed.contains(&key.as_str()) {
                return Err(ProblemError::UnknownKey {
                    file: self.file.to_string(),
                    key: format!("{prefix}{key}"),
                    hint: closest_key(key, allowed).map(|h| format!("{prefix}{h}")),
                    allowed: allowed.iter().map(|s| s.to_string()).collect(),
                });
            }
        }
        Ok(())
    }
}

fn type_name(v: &Value) -> String {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a datetime",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
    .to_string()
}

/// A finite real number (TOML integer or float).
pub(super) fn number(ctx: &Ctx, field: &str, v: &Value) -> Result<f64, ProblemError> {
    let x = match v {
        Value::Integer(i) => *i as f64,
        Value::Float(f) => *f,
        other => return Err(ctx.invalid(field, "a number", type_name(other))),
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ctx.invalid(field, "a finite number", format!("{x}")))
    }
}

/// A matrix given as a non-empty array of equally long, non-empty rows of finite numbers.
pub(super) fn matrix(ctx: &Ctx, field: &str, v: &Value) -> Result<DMatrix<f64>, ProblemError> {
    let rows = v
        .as_array()
        .ok_or_else(|| ctx.invalid(field, "an array of rows", type_name(v)))?;
    if rows.is_empty() {
        return Err(ctx.invalid(field, "a non-empty array of rows", "[]"));
    }
    let mut data = Vec::new();
    let mut ncols = None;
    for (i, row) in rows.iter().enumerate() {
        let row_field = format!("{field} row {}", i + 1);
        let row = row.as_array().ok_or_else(|| {
            ctx.invalid(
                &row_field,
                "an array of numbers (matrices are arrays of rows)",
                type_name(row),
            )
        })?;
        match ncols {
            None if row.is_empty() => {
                return Err(ctx.invalid(&row_field, "a non-empty row", "[]"));
            }
            None => ncols = Some(row.len()),
            Some(n) if n != row.len() => {
                return Err(ctx.invalid(
                    &row_field,
                    &format!("{n} entries like row 1 (ragged rows)"),
                    format!("{} entries", row.len()),
                ));
            }
            Some(_) => {}
        }
        for (j, x) in row.iter().enumerate() {
            data.push(number(ctx, &format!("{field}[{}][{}]", i + 1, j + 1), x)?);
        }
    }
    Ok(DMatrix::from_row_slice(
        rows.len(),
        ncols.unwrap_or(0),
        &data,
    ))
}

fn dimension_error(ctx: &Ctx, prefix: &str, e: DimensionError) -> ProblemError {
    match e {
        DimensionError::WrongShape {
            matrix,
            expected_rows,
            expected_cols,
            found_rows,
            found_cols,
        } => {
            let what = match matrix {
                "B1" | "B2" => format!("{expected_rows} rows (the states of A)"),
                "C1" => format!("{expected_cols} columns (the states of A)"),
                "D11" => format!("{expected_rows}x{expected_cols} (rows of C1 x columns of B1)"),
                "D12" => format!("{expected_rows}x{expected_cols} (rows of C1 x columns of B2)"),
                _ => format!("{expected_rows}x{expected_cols}"),
            };
            ctx.invalid(
                &format!("{prefix}{matrix}"),
                &what,
                format!("{found_rows}x{found_cols}"),
            )
        }
        DimensionError::NotSquare { rows, cols } => ctx.invalid(
            &format!("{prefix}A"),
            "a square matrix",
            format!("{rows}x{cols}"),
        ),
    }
}

fn optional_matrix(
    ctx: &Ctx,
    table: &Table,
    prefix: &str,
    key: &str,
) -> Result<Option<DMatrix<f64>>, ProblemError> {
    table
        .get(key)
        .map(|v| matrix(ctx, &format!("{prefix}{key}"), v))
        .transpose()
}

/// Parses `[plant]`.
pub(super) fn parse_plant(ctx: &Ctx, v: &Value) -> Result<Plant, ProblemError> {
    let table = v
        .as_table()
        .ok_or_else(|| ctx.invalid("plant", "a table [plant]", type_name(v)))?;
    ctx.check_keys(table, "plant.", PLANT_KEYS)?;
    let required = |key: &str| -> Result<DMatrix<f64>, ProblemError> {
        let v = table
            .get(key)
            .ok_or_else(|| ctx.missing(&format!("plant.{key}"), "a matrix, as an array of rows"))?;
        matrix(ctx, &format!("plant.{key}"), v)
    };
    let a = required("A")?;
    let b1 = required("B1")?;
    let b2 = required("B2")?;
    let c1 = required("C1")?;
    let d12 = required("D12")?;
    let d11 = optional_matrix(ctx, table, "plant.", "D11")?;
    Plant::new(a, b1, b2, c1, d11, d12).map_err(|e| dimension_error(ctx, "plant.", e))
}

/// Parses the `[[uncertainty]]` array against the nominal plant.
pub(super) fn parse_uncertainty(
    ctx: &Ctx,
    nominal: Plant,
    v: Option<&Value>,
) -> Result<UncertainPlant, ProblemError> {
    let Some(v) = v else {
        return Ok(UncertainPlant::certain(nominal));
    };
    let entries = v.as_array().ok_or_else(|| {
        ctx.invalid(
            "uncertainty",
            "an array of tables [[uncertainty]]",
            type_name(v),
        )
    })?;
    if entries.len() > MAX_PARAMETERS {
        return Err(ctx.invalid(
            "uncertainty",
            &format!("at most {MAX_PARAMETERS} parameters"),
            format!("{}", entries.len()),
        ));
    }
    let mut params: Vec<UncertainParameter> = Vec::with_capacity(entries.len());
    for (i, entry) in entries.iter().enumerate() {
        let label = format!("uncertainty[{}]", i + 1);
        let table = entry
            .as_table()
            .ok_or_else(|| ctx.invalid(&label, "a table", type_name(entry)))?;
        let name = match table.get("name") {
            Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(Value::String(_)) => {
                return Err(ctx.invalid(&format!("{label}.name"), "a non-empty string", "\"\""))
            }
            Some(other) => {
                return Err(ctx.invalid(&format!("{label}.name"), "a string", type_name(other)))
            }
            None => {
                return Err(ctx.missing(&format!("{label}.name"), "a string naming the parameter"))
            }
        };
        check_name(ctx, &format!("{label}.name"), &name)?;
        let prefix = format!("uncertainty \"{name}\".");
        ctx.check_keys(table, &prefix, UNCERTAINTY_KEYS)?;
        if params.iter().any(|p| p.name == name) {
            return Err(ctx.invalid(
                &format!("{label}.name"),
                "a unique parameter name",
                format!("duplicate \"{name}\""),
            ));
        }
        let range_field = format!("{prefix}range");
        let range = table
            .get("range")
            .ok_or_else(|| ctx.missing(&range_field, "[lo, hi] with lo < hi"))?;
        let pair = range.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
            ctx.invalid(&range_field, "[lo, hi] (two numbers)", format!("{range}"))
        })?;
        let lo = number(ctx, &range_field, &pair[0])?;
        let hi = number(ctx, &range_field, &pair[1])?;
        if lo >= hi {
            return Err(ctx.invalid(
                &range_field,
                "lo < hi (a non-empty interval)",
                format!("[{lo}, {hi}]"),
            ));
        }
        let direction = PlantDirection {
            a: optional_matrix(ctx, table, &prefix, "A")?,
            b1: optional_matrix(ctx, table, &prefix, "B1")?,
            b2: optional_matrix(ctx, table, &prefix, "B2")?,
            c1: optional_matrix(ctx, table, &prefix, "C1")?,
            d11: optional_matrix(ctx, table, &prefix, "D11")?,
            d12: optional_matrix(ctx, table, &prefix, "D12")?,
        };
        params.push(UncertainParameter {
            name,
            lo,
            hi,
            direction,
        });
    }
    // Check shapes one parameter at a time so the message can name it.
    for p in &params {
        UncertainPlant::new(nominal.clone(), vec![p.clone()])
            .map_err(|e| dimension_error(ctx, &format!("uncertainty \"{}\".", p.name), e))?;
    }
    UncertainPlant::new(nominal, params).map_err(|e| dimension_error(ctx, "uncertainty.", e))
}

fn optional_string(ctx: &Ctx, table: &Table, key: &str) -> Result<Option<String>, ProblemError> {
    match table.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(other) => Err(ctx.invalid(key, "a string", type_name(other))),
    }
}

/// Parses the optional H2 channel `z2 = C2 x + D22 u` of a generic file (`plant.C2`,
/// `plant.D22`, and per parameter `C2`, `D22` directions): the plant with `C1 := C2`,
/// `D12 := D22`, `D11 := 0`; `None` without `plant.C2`.
fn parse_h2_channel(
    ctx: &Ctx,
    plant: &UncertainPlant,
    plant_value: &Value,
    uncertainty: Option<&Value>,
) -> Result<Option<UncertainPlant>, ProblemError> {
    let table = plant_value.as_table().expect("parsed as a table before");
    let c2 = optional_matrix(ctx, table, "plant.", "C2")?;
    let d22 = optional_matrix(ctx, table, "plant.", "D22")?;
    let Some(c2) = c2 else {
        if d22.is_some() {
            return Err(ctx.missing("plant.C2", "a matrix (D22 is given, C2 is not)"));
        }
        return Ok(None);
    };
    let nominal = &plant.nominal;
    let (n, nu, nw) = (
        nominal.n_states(),
        nominal.n_inputs(),
        nominal.n_disturbances(),
    );
    if c2.ncols() != n || c2.nrows() == 0 {
        return Err(ctx.invalid(
            "plant.C2",
            &format!("{n} columns (the states of A) and at least one row"),
            format!("{}x{}", c2.nrows(), c2.ncols()),
        ));
    }
    let nz2 = c2.nrows();
    let d22 = d22.unwrap_or_else(|| DMatrix::zeros(nz2, nu));
    if d22.shape() != (nz2, nu) {
        return Err(ctx.invalid(
            "plant.D22",
            &format!("{nz2}x{nu} (the rows of C2, the columns of B2)"),
            format!("{}x{}", d22.nrows(), d22.ncols()),
        ));
    }
    let mut channel = nominal.clone();
    channel.c1 = c2;
    channel.d12 = d22;
    channel.d11 = DMatrix::zeros(nz2, nw);
    let entries: Vec<&Table> = uncertainty
        .and_then(|v| v.as_array())
        .map(|a| a.iter().filter_map(|e| e.as_table()).collect())
        .unwrap_or_default();
    let mut params = Vec::with_capacity(plant.parameters.len());
    for (p, table) in plant.parameters.iter().zip(entries) {
        let prefix = format!("uncertainty \"{}\".", p.name);
        let mut q = p.clone();
        q.direction.c1 = optional_matrix(ctx, table, &prefix, "C2")?;
        q.direction.d12 = optional_matrix(ctx, table, &prefix, "D22")?;
        q.direction.d11 = None;
        for (key, m, shape) in [
            ("C2", &q.direction.c1, (nz2, n)),
            ("D22", &q.direction.d12, (nz2, nu)),
        ] {
            if let Some(m) = m {
                if m.shape() != shape {
                    return Err(ctx.invalid(
                        &format!("{prefix}{key}"),
                        &format!("{}x{} (the shape of plant.{key})", shape.0, shape.1),
                        format!("{}x{}", m.nrows(), m.ncols()),
                    ));
                }
            }
        }
        params.push(q);
    }
    UncertainPlant::new(channel, params)
        .map(Some)
        .map_err(|e| dimension_error(ctx, "plant.", e))
}

/// Parses the `[[region]]` array: each table has `shape` (`half-plane`, `disk`, `sector`,
/// `strip`) and that shape's numbers (`max_real`; `center`, `radius`; `angle_deg`;
/// `max_imag`), as [`crate::synth::Region`] documents them.
pub(super) fn parse_regions(
    ctx: &Ctx,
    v: Option<&Value>,
) -> Result<Vec<crate::synth::Region>, ProblemError> {
    use crate::synth::Region;
    let Some(v) = v else {
        return Ok(Vec::new());
    };
    let entries = v
        .as_array()
        .ok_or_else(|| ctx.invalid("region", "an array of tables [[region]]", type_name(v)))?;
    let mut regions = Vec::with_capacity(entries.len());
    for (i, entry) in entries.iter().enumerate() {
        let label = format!("region[{}]", i + 1);
        let table = entry
            .as_table()
            .ok_or_else(|| ctx.invalid(&label, "a table", type_name(entry)))?;
        ctx.check_keys(table, &format!("{label}."), REGION_KEYS)?;
        let num = |key: &str| -> Result<f64, ProblemError> {
            let field = format!("{label}.{key}");
            let v = table
                .get(key)
                .ok_or_else(|| ctx.missing(&field, "a number"))?;
            number(ctx, &field, v)
        };
        let shape_field = format!("{label}.shape");
        let region = match table.get("shape") {
            Some(Value::String(s)) => match s.as_str() {
                "half-plane" => Region::HalfPlane {
                    max_real: num("max_real")?,
                },
                "disk" => Region::Disk {
                    center: num("center")?,
                    radius: num("radius")?,
                },
                "sector" => Region::Sector {
                    half_angle_deg: num("angle_deg")?,
                },
                "strip" => Region::Strip {
                    max_imag: num("max_imag")?,
                },
                other => {
                    return Err(ctx.invalid(
                        &shape_field,
                        "\"half-plane\", \"disk\", \"sector\" or \"strip\"",
                        format!("\"{other}\""),
                    ))
                }
            },
            Some(other) => return Err(ctx.invalid(&shape_field, "a string", type_name(other))),
            None => {
                return Err(ctx.missing(
                    &shape_field,
                    "\"half-plane\", \"disk\", \"sector\" or \"strip\"",
                ))
            }
        };
        let own: &[&str] = match region {
            Region::HalfPlane { .. } => &["shape", "max_real"],
            Region::Disk { .. } => &["shape", "center", "radius"],
            Region::Sector { .. } => &["shape", "angle_deg"],
            Region::Strip { .. } => &["shape", "max_imag"],
        };
        if let Some(extra) = table.keys().find(|k| !own.contains(&k.as_str())) {
            return Err(ctx.invalid(
                &format!("{label}.{extra}"),
                &format!("only {} for this shape", own.join(", ")),
                format!("{extra} given"),
            ));
        }
        if let Err(e) = region.validate() {
            let (field, expected, value) = match &e {
                crate::synth::RegionError::OutOfRange {
                    field,
                    expected,
                    value,
                    ..
                } => (
                    match *field {
                        "angle_deg" => "angle_deg",
                        other => other,
                    },
                    *expected,
                    *value,
                ),
                _ => ("shape", "a valid region", f64::NAN),
            };
            return Err(ctx.invalid(&format!("{label}.{field}"), expected, format!("{value}")));
        }
        regions.push(region);
    }
    Ok(regions)
}

/// Parses a whole problem table.
pub(super) fn parse(table: &Table, file: &str) -> Result<Problem, ProblemError> {
    let ctx = Ctx { file };
    ctx.check_keys(table, "", TOP_LEVEL_KEYS)?;
    let name = optional_string(&ctx, table, "name")?.unwrap_or_default();
    check_name(&ctx, "name", &name)?;
    let description = optional_string(&ctx, table, "description")?;
    let mut h2_channel = None;
    let (plant, twip) = match (table.get("plant"), table.get("twip")) {
        (Some(_), Some(_)) => {
            return Err(ctx.invalid("twip", "either [plant] or [twip], not both", "both"));
        }
        (None, None) => {
            return Err(ctx.missing(
                "plant",
                "a [plant] table with A, B1, B2, C1, D12 (or a [twip] section)",
            ));
        }
        (Some(plant_value), None) => {
            let nominal = parse_plant(&ctx, plant_value)?;
            let plant = parse_uncertainty(&ctx, nominal, table.get("uncertainty"))?;
            h2_channel = parse_h2_channel(&ctx, &plant, plant_value, table.get("uncertainty"))?;
            (plant, None)
        }
        (None, Some(twip_value)) => {
            if table.contains_key("uncertainty") {
                return Err(ctx.invalid(
                    "uncertainty",
                    "no [[uncertainty]] with [twip] (use twip.uncertainty)",
                    "[[uncertainty]]",
                ));
            }
            let section = deserialize_section::<TwipSection>(&ctx, "twip", twip_value)?;
            let plant = section
                .to_uncertain_plant()
                .map_err(|e| ctx.invalid_section("twip", e))?;
            (plant, Some(section))
        }
    };
    let specs = table
        .get("specs")
        .map(|v| deserialize_section::<SimSpec>(&ctx, "specs", v))
        .transpose()?;
    if let Some(spec) = &specs {
        spec.validate(plant.nominal.n_states())
            .map_err(|e| ctx.invalid_section("specs", e))?;
    }
    let regions = parse_regions(&ctx, table.get("region"))?;
    Ok(Problem {
        name,
        description,
        source: None,
        plant,
        twip,
        specs,
        regions,
        h2_channel,
    })
}

/// Deserialises a serde-described section (`[twip]`, `[specs]`), mapping serde's message.
fn deserialize_section<T: serde::de::DeserializeOwned>(
    ctx: &Ctx,
    section: &str,
    v: &Value,
) -> Result<T, ProblemError> {
    v.clone().try_into::<T>().map_err(|e| {
        ctx.invalid_section(section, e.message().lines().collect::<Vec<_>>().join("; "))
    })
}
