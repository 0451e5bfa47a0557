//! The results table: rows of named cells, flattened generically from JSON (objects as
//! `a.b`, arrays as `a[0]`), so a field added to `sim::Summary` later is a column without
//! a change here; written as Parquet (arrow arrays) and CSV, and read back from Parquet
//! for the merge.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use crate::SweepError;

/// One cell of the table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Null,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
}

impl Cell {
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Cell::Int(i) => Some(*i as f64),
            Cell::Float(x) => Some(*x),
            Cell::Bool(b) => Some(f64::from(u8::from(*b))),
            _ => None,
        }
    }

    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Cell::Null => serde_json::Value::Null,
            Cell::Bool(b) => (*b).into(),
            Cell::Int(i) => (*i).into(),
            // Non-finite floats have no JSON form; serde_json writes them as null too.
            Cell::Float(x) => {
                serde_json::Number::from_f64(*x).map_or(serde_json::Value::Null, Into::into)
            }
            Cell::Str(s) => s.clone().into(),
        }
    }

    /// As text (CSV, the page): floats in the shortest form that reads back exactly.
    pub fn text(&self) -> String {
        match self {
            Cell::Null => String::new(),
            Cell::Bool(b) => b.to_string(),
            Cell::Int(i) => i.to_string(),
            Cell::Float(x) => format!("{x:?}"),
            Cell::Str(s) => s.clone(),
        }
    }
}

/// One row: column name → cell. Column order is decided when the table is written.
pub type Row = BTreeMap<String, Cell>;

/// Adds `value` to `row` under `name`, flattening objects (`name.key`) and arrays
/// (`name[i]`) down to scalars.
pub fn flatten_into(row: &mut Row, name: &str, value: &serde_json::Value) {
    use serde_json::Value as J;
    match value {
        J::Null => {
            row.insert(name.to_string(), Cell::Null);
        }
        J::Bool(b) => {
            row.insert(name.to_string(), Cell::Bool(*b));
        }
        J::Number(n) => {
            let cell = match (n.as_i64(), n.as_f64()) {
                (Some(i), _) if !n.is_f64() => Cell::Int(i),
                (_, Some(x)) => Cell::Float(x),
                _ => Cell::Str(n.to_string()),
            };
            row.insert(name.to_string(), cell);
        }
        J::String(s) => {
            row.insert(name.to_string(), Cell::Str(s.clone()));
        }
        J::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                flatten_into(row, &format!("{name}[{i}]"), v);
            }
        }
        J::Object(o) => {
            for (k, v) in o {
                let key = if name.is_empty() {
                    k.clone()
                } else {
                    format!("{name}.{k}")
                };
                flatten_into(row, &key, v);
            }
        }
    }
}

/// The prefix of a summary key that is also a scenario section (see [`summary_column`]).
/// Largest sweep table (`results.parquet`, a shard's `K-of-N.parquet`) read back, bytes:
/// 1 GiB, some million cases; every row is decoded into memory.
pub const MAX_TABLE_BYTES: u64 = 1 << 30;

pub const SUMMARY_PREFIX: &str = "summary.";

/// The sections of a scenario (`robot`, …, `obstacles`, `events`): the first part of
/// every swept field's name.
fn scenario_sections() -> &'static [String] {
    static SECTIONS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    SECTIONS.get_or_init(|| {
        toml::Table::try_from(sim::Scenario::default())
            .expect("a scenario serialises")
            .keys()
            .cloned()
            .collect()
    })
}

/// The column of summary key `key`: the key itself, or `summary.KEY` when a scenario
/// section has that name. Swept fields are named by the scenario (`obstacles.forearm.
/// position`, a whole `obstacles` list as `obstacles[0].radius`), and the summary's
/// per-obstacle verdicts are its `obstacles` list: under one name the row's summary
/// cells overwrote the swept ones. With the prefix the two never share a name, whatever
/// keys the summary gains.
pub fn summary_column(key: &str) -> String {
    if scenario_sections().iter().any(|s| s == key) {
        format!("{SUMMARY_PREFIX}{key}")
    } else {
        key.to_string()
    }
}

/// The summary key a column belongs to (`summary.obstacles[0].peak_contact_force` →
/// `obstacles`, `peak_abs_torque[2]` → `peak_abs_torque`), for its rank and its unit;
/// `None` for a swept field (its first part is a scenario section).
fn summary_key(name: &str) -> Option<&str> {
    let is_section = |n: &str| scenario_sections().iter().any(|s| s == first_part(n));
    match name.strip_prefix(SUMMARY_PREFIX) {
        Some(rest) if is_section(rest) => Some(first_part(rest)),
        _ if is_section(name) => None,
        _ => Some(first_part(name)),
    }
}

/// `a` of `a.b[0]` or `a[0].b`.
fn first_part(name: &str) -> &str {
    name.split(['[', '.']).next().unwrap_or(name)
}

/// A row's cells from its JSON object form (the journal's lines).
pub fn row_from_json(o: &serde_json::Map<String, serde_json::Value>) -> Row {
    let mut row = Row::new();
    for (k, v) in o {
        flatten_into(&mut row, k, v);
    }
    row
}

/// What a table is written with besides its rows: the swept fields (the columns after
/// `case_id`, `status` and `message`), the unit of each summary key, and key–value
/// metadata stored in the Parquet schema.
#[derive(Clone, Debug, Default)]
pub struct TableMeta {
    pub fields: Vec<String>,
    pub units: BTreeMap<String, String>,
    pub metadata: HashMap<String, String>,
}

/// The columns of `rows` in their order: `case_id`, `status`, `message`, the swept
/// fields (in the sweep file's order, vector entries by index), the summary's keys in
/// `sim::stats::SUMMARY_UNITS` order, then any other column by name, indices in numeric
/// order.
pub fn columns(rows: &[Row], fields: &[String]) -> Vec<String> {
    let names: BTreeSet<&String> = rows.iter().flat_map(|r| r.keys()).collect();
    let known: Vec<&str> = sim::stats::SUMMARY_UNITS.iter().map(|(k, _)| *k).collect();
    let rank = |name: &str| -> (usize, usize, Vec<NamePart>) {
        let head = ["case_id", "status", "message"];
        if let Some(i) = head.iter().position(|h| *h == name) {
            return (0, i, Vec::new());
        }
        let base = name.split('[').next().unwrap_or(name);
        if let Some(i) = fields.iter().position(|f| f == base) {
            return (1, i, parts(name));
        }
        let top = summary_key(name);
        if let Some(i) = known.iter().position(|k| Some(*k) == top) {
            return (2, i, parts(name));
        }
        (3, 0, parts(name))
    };
    let mut out: Vec<String> = names.into_iter().cloned().collect();
    out.sort_by_cached_key(|n| rank(n));
    out
}

/// A column name split into text and numbers, so `a[10]` sorts after `a[2]`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum NamePart {
    Num(u64),
    Text(String),
}

fn parts(name: &str) -> Vec<NamePart> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut digits = false;
    for c in name.chars() {
        if c.is_ascii_digit() != digits && !cur.is_empty() {
            out.push(part(&cur, digits));
            cur.clear();
        }
        digits = c.is_ascii_digit();
        cur.push(c);
    }
    if !cur.is_empty() {
        out.push(part(&cur, digits));
    }
    out
}

fn part(s: &str, digits: bool) -> NamePart {
    match (digits, s.parse()) {
        (true, Ok(n)) => NamePart::Num(n),
        _ => NamePart::Text(s.to_string()),
    }
}

/// The arrow type of a column from its cells: integers → Int64, numbers → Float64,
/// booleans → Boolean, anything else (text, mixed, all missing) → Utf8.
fn column_type<'a>(cells: impl Iterator<Item = &'a Cell>) -> DataType {
    let (mut int, mut float, mut boolean, mut other) = (false, false, false, false);
    for c in cells {
        match c {
            Cell::Null => {}
            Cell::Int(_) => int = true,
            Cell::Float(_) => float = true,
            Cell::Bool(_) => boolean = true,
            Cell::Str(_) => other = true,
        }
    }
    match (int, float, boolean, other) {
        (true, false, false, false) => DataType::Int64,
        (_, true, false, false) => DataType::Float64,
        (false, false, true, false) => DataType::Boolean,
        _ => DataType::Utf8,
    }
}

/// The rows as one arrow batch (missing cells are nulls), sorted by `case_id`.
pub fn to_batch(rows: &[Row], meta: &TableMeta) -> Result<RecordBatch, SweepError> {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| match r.get("case_id") {
        Some(Cell::Int(i)) => *i,
        _ => i64::MAX,
    });
    let names = columns(rows, &meta.fields);
    let mut fields = Vec::with_capacity(names.len());
    let mut arrays: Vec<ArrayRef> = Vec::with_capacity(names.len());
    for name in &names {
        let cells: Vec<&Cell> = sorted
            .iter()
            .map(|r| r.get(name).unwrap_or(&Cell::Null))
            .collect();
        let ty = column_type(cells.iter().copied());
        let array: ArrayRef = match ty {
            DataType::Int64 => Arc::new(Int64Array::from_iter(cells.iter().map(|c| match c {
                Cell::Int(i) => Some(*i),
                _ => None,
            }))),
            DataType::Float64 => Arc::new(Float64Array::from_iter(
                cells
                    .iter()
                    .map(|c| c.as_f64().filter(|_| !matches!(c, Cell::Null))),
            )),
            DataType::Boolean => Arc::new(BooleanArray::from_iter(cells.iter().map(|c| match c {
                Cell::Bool(b) => Some(*b),
                _ => None,
            }))),
            _ => Arc::new(StringArray::from_iter(cells.iter().map(|c| match c {
                Cell::Null => None,
                c => Some(c.text()),
            }))),
        };
        let mut field = Field::new(name, ty, true);
        if let Some(unit) = summary_key(name).and_then(|k| meta.units.get(k)) {
            field = field.with_metadata(HashMap::from([("unit".to_string(), unit.clone())]));
        }
        fields.push(field);
        arrays.push(array);
    }
    let schema = Schema::new_with_metadata(fields, meta.metadata.clone());
    let options = arrow_array::RecordBatchOptions::new().with_row_count(Some(sorted.len()));
    RecordBatch::try_new_with_options(Arc::new(schema), arrays, &options)
        .map_err(|e| SweepError::Other(format!("cannot build the results table: {e}")))
}

/// Writes `rows` to `path` as Parquet, atomically (a temporary file beside it, renamed).
pub fn write_parquet(path: &Path, rows: &[Row], meta: &TableMeta) -> Result<(), SweepError> {
    let batch = to_batch(rows, meta)?;
    atomic_write(path, |file| {
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build();
        let mut w =
            ArrowWriter::try_new(file, batch.schema(), Some(props)).map_err(|e| e.to_string())?;
        w.write(&batch).map_err(|e| e.to_string())?;
        w.close().map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Writes `rows` to `path` as CSV (the Parquet file's columns and order), atomically.
pub fn write_csv(path: &Path, rows: &[Row], meta: &TableMeta) -> Result<(), SweepError> {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| match r.get("case_id") {
        Some(Cell::Int(i)) => *i,
        _ => i64::MAX,
    });
    let names = columns(rows, &meta.fields);
    atomic_write(path, |file| {
        let mut w = csv::Writer::from_writer(file);
        w.write_record(&names).map_err(|e| e.to_string())?;
        for r in sorted {
            w.write_record(
                names
                    .iter()
                    .map(|n| r.get(n).map_or(String::new(), Cell::text)),
            )
            .map_err(|e| e.to_string())?;
        }
        w.flush().map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Reads a Parquet table back into rows (missing cells as [`Cell::Null`]) and its schema
/// metadata.
pub fn read_parquet(path: &Path) -> Result<(Vec<Row>, HashMap<String, String>), SweepError> {
    let bad =
        |e: String| SweepError::Other(format!("{}: cannot read the table: {e}", path.display()));
    // A shard file that is a FIFO would block the open (dynamics::regular_file), and one
    // of any size would be decoded into memory: its type and size first.
    let (file, len) = dynamics::open_regular_file(path).map_err(|e| bad(e.to_string()))?;
    if len > MAX_TABLE_BYTES {
        let e = dynamics::FileError::TooLarge {
            len,
            limit: MAX_TABLE_BYTES,
            what: "sweep table",
        };
        return Err(bad(format!(
            "{e}: too large to merge on one machine; read the tables with pyarrow or polars \
             instead"
        )));
    }
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| bad(e.to_string()))?;
    let metadata = builder.schema().metadata().clone();
    let reader = builder.build().map_err(|e| bad(e.to_string()))?;
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| bad(e.to_string()))?;
        let schema = batch.schema();
        let start = rows.len();
        rows.resize(start + batch.num_rows(), Row::new());
        for (f, col) in schema.fields().iter().zip(batch.columns()) {
            for i in 0..batch.num_rows() {
                // A missing cell stays a column: a column missing in every row (a summary
                // field that is None throughout) is still in the merged table.
                if col.is_null(i) {
                    rows[start + i].insert(f.name().clone(), Cell::Null);
                    continue;
                }
                let cell = match f.data_type() {
                    DataType::Int64 => Cell::Int(
                        col.as_any()
                            .downcast_ref::<Int64Array>()
                            .expect("typed")
                            .value(i),
                    ),
                    DataType::Float64 => Cell::Float(
                        col.as_any()
                            .downcast_ref::<Float64Array>()
                            .expect("typed")
                            .value(i),
                    ),
                    DataType::Boolean => Cell::Bool(
                        col.as_any()
                            .downcast_ref::<BooleanArray>()
                            .expect("typed")
                            .value(i),
                    ),
                    DataType::Utf8 => Cell::Str(
                        col.as_any()
                            .downcast_ref::<StringArray>()
                            .expect("typed")
                            .value(i)
                            .to_string(),
                    ),
                    other => {
                        return Err(bad(format!(
                            "column {} has type {other}, not one a sweep writes",
                            f.name()
                        )))
                    }
                };
                rows[start + i].insert(f.name().clone(), cell);
            }
        }
    }
    Ok((rows, metadata))
}

/// Writes through `fill` into `PATH.partial-PID`, syncs it and renames it over `path`: a
/// reader never sees half a table, and a failed write leaves the old file.
pub fn atomic_write(
    path: &Path,
    fill: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), SweepError> {
    let tmp = partial_path(path);
    let io = |e: String| SweepError::Other(format!("cannot write {}: {e}", path.display()));
    let result = (|| {
        let mut file = File::create(&tmp).map_err(|e| e.to_string())?;
        fill(&mut file)?;
        file.sync_all().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, path).map_err(|e| e.to_string())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

fn partial_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 22: a shard's table is read with a size limit; a larger one is refused
    /// unread, in one line naming it.
    #[test]
    fn a_table_over_its_size_limit_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("1-of-2.parquet");
        File::create(&path)
            .unwrap()
            .set_len(MAX_TABLE_BYTES * 3 / 2)
            .unwrap();
        let e = read_parquet(&path).unwrap_err().to_string();
        assert!(
            e.contains("1-of-2.parquet: cannot read the table: is 1.5 GiB, over the 1 GiB a sweep table may be: too large"),
            "{e}"
        );
        assert!(!e.contains('\n'));
    }

    #[test]
    fn flattening_names_objects_and_arrays() {
        let v =
            serde_json::json!({"a": 1, "b": [1.5, 2.0], "c": {"d": [true], "e": null}, "s": "x"});
        let row = row_from_json(v.as_object().unwrap());
        assert_eq!(row["a"], Cell::Int(1));
        assert_eq!(row["b[0]"], Cell::Float(1.5));
        assert_eq!(row["b[1]"], Cell::Float(2.0));
        assert_eq!(row["c.d[0]"], Cell::Bool(true));
        assert_eq!(row["c.e"], Cell::Null);
        assert_eq!(row["s"], Cell::Str("x".into()));
        assert_eq!(row.len(), 6);
    }

    #[test]
    fn column_order_puts_indices_in_numeric_order() {
        let mut row = Row::new();
        for n in [
            "x[10]",
            "x[2]",
            "status",
            "case_id",
            "peak_contact_force",
            "zzz",
            "ax[1]",
            "ax[0]",
        ] {
            row.insert(n.into(), Cell::Int(0));
        }
        let cols = columns(&[row], &["ax".to_string()]);
        assert_eq!(
            cols,
            [
                "case_id",
                "status",
                "ax[0]",
                "ax[1]",
                "peak_contact_force",
                "x[2]",
                "x[10]",
                "zzz"
            ]
        );
    }

    #[test]
    fn parquet_round_trip_keeps_every_cell() {
        let dir = tempfile::tempdir().unwrap();
        let mut a = Row::new();
        a.insert("case_id".into(), Cell::Int(1));
        a.insert("f".into(), Cell::Float(0.1));
        a.insert("s".into(), Cell::Str("ok".into()));
        let mut b = Row::new();
        b.insert("case_id".into(), Cell::Int(0));
        b.insert("f".into(), Cell::Float(-3.0));
        b.insert("flag".into(), Cell::Bool(true));
        let path = dir.path().join("t.parquet");
        let meta = TableMeta {
            metadata: HashMap::from([("k".to_string(), "v".to_string())]),
            ..TableMeta::default()
        };
        write_parquet(&path, &[a.clone(), b.clone()], &meta).unwrap();
        let (rows, md) = read_parquet(&path).unwrap();
        assert_eq!(md.get("k").map(String::as_str), Some("v"));
        b.insert("s".into(), Cell::Null);
        a.insert("flag".into(), Cell::Null);
        assert_eq!(rows, vec![b, a]);
    }
}
