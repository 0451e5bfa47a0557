//! `safetrack sweep merge DIR`: the shards' tables (`DIR/shards/K-of-N.parquet`) into the
//! table one machine would have written, after checking that they are the N shards of one
//! sweep and hold every case exactly once.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use crate::page::PageSpec;
use crate::table::{read_parquet, write_csv, write_parquet, Cell, Row, TableMeta};
use crate::SweepError;

/// What a merge wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    pub shards: u64,
    pub cases: u64,
    pub table: PathBuf,
}

pub fn merge(dir: &Path) -> Result<Merged, SweepError> {
    let shards_dir = dir.join("shards");
    let err = |m: String| SweepError::Other(format!("{}: {m}", shards_dir.display()));
    let entries = std::fs::read_dir(&shards_dir)
        .map_err(|e| err(format!("cannot read the shards folder: {e}")))?;
    // K-of-N.parquet files, by N then K.
    let mut found: BTreeMap<u64, BTreeMap<u64, PathBuf>> = BTreeMap::new();
    for e in entries {
        let e = e.map_err(|e| err(format!("cannot read the shards folder: {e}")))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix(".parquet") else {
            continue;
        };
        let Some((k, n)) = stem.split_once("-of-") else {
            continue;
        };
        if let (Ok(k), Ok(n)) = (k.parse::<u64>(), n.parse::<u64>()) {
            found.entry(n).or_default().insert(k, e.path());
        }
    }
    if found.is_empty() {
        return Err(err(
            "no shard tables (K-of-N.parquet) in it; run the shards first".into(),
        ));
    }
    if found.len() > 1 {
        let ns: Vec<String> = found.keys().map(|n| n.to_string()).collect();
        return Err(err(format!(
            "holds shards of different splits (N = {}); remove the stale ones",
            ns.join(", ")
        )));
    }
    let (&n, files) = found.iter().next().expect("one split");
    let missing: Vec<String> = (1..=n)
        .filter(|k| !files.contains_key(k))
        .map(|k| format!("{k}-of-{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(err(format!(
            "missing shard(s) {}: run them, then merge again",
            missing.join(", ")
        )));
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut meta0: Option<HashMap<String, String>> = None;
    let mut seen: HashMap<i64, u64> = HashMap::new();
    for (&k, path) in files {
        let (shard_rows, meta) = read_parquet(path)?;
        let key = |m: &HashMap<String, String>, k: &str| m.get(k).cloned().unwrap_or_default();
        let expected = format!("{k}/{n}");
        if key(&meta, "safetrack.sweep.shard") != expected {
            return Err(SweepError::Other(format!(
                "{}: is not shard {expected} of a sweep (its metadata says \"{}\")",
                path.display(),
                key(&meta, "safetrack.sweep.shard")
            )));
        }
        if let Some(m0) = &meta0 {
            for field in ["safetrack.sweep.fingerprint", "safetrack.sweep.cases"] {
                if key(m0, field) != key(&meta, field) {
                    return Err(SweepError::Other(format!(
                        "{}: belongs to another sweep than shard 1-of-{n} ({field} {} vs {})",
                        path.display(),
                        key(&meta, field),
                        key(m0, field)
                    )));
                }
            }
        }
        for r in &shard_rows {
            let Some(Cell::Int(id)) = r.get("case_id") else {
                return Err(SweepError::Other(format!(
                    "{}: a row without case_id",
                    path.display()
                )));
            };
            if (*id as u64) % n != k - 1 {
                return Err(SweepError::Other(format!(
                    "{}: case {id} does not belong to shard {k}/{n}",
                    path.display()
                )));
            }
            if let Some(other) = seen.insert(*id, k) {
                return Err(SweepError::Other(format!(
                    "{}: case {id} is there twice (also in shard {other}/{n})",
                    path.display()
                )));
            }
        }
        meta0.get_or_insert(meta);
        rows.extend(shard_rows);
    }
    let meta = meta0.expect("at least one shard");
    let total: u64 = meta
        .get("safetrack.sweep.cases")
        .and_then(|c| c.parse().ok())
        .ok_or_else(|| err("the shards do not say how many cases the sweep has".into()))?;
    let absent: Vec<String> = (0..total as i64)
        .filter(|id| !seen.contains_key(id))
        .take(10)
        .map(|i| i.to_string())
        .collect();
    if !absent.is_empty() || seen.len() as u64 != total {
        return Err(err(format!(
            "the shards hold {} of the {total} cases; missing: {}{} (a shard that did not finish: run it again with the same --out, then merge)",
            seen.len(),
            absent.join(", "),
            if (total - seen.len() as u64) > 10 { ", …" } else { "" }
        )));
    }
    let page: PageSpec = meta
        .get("safetrack.sweep.page")
        .and_then(|p| serde_json::from_str(p).ok())
        .ok_or_else(|| err("the shards do not carry the sweep's page settings".into()))?;
    let mut metadata = meta.clone();
    metadata.remove("safetrack.sweep.shard");
    let table_meta = TableMeta {
        fields: page.axes.iter().chain(&page.random).cloned().collect(),
        units: crate::run::units(),
        metadata,
    };
    rows.sort_by_key(|r| match r.get("case_id") {
        Some(Cell::Int(i)) => *i,
        _ => i64::MAX,
    });
    let table = dir.join("results.parquet");
    write_parquet(&table, &rows, &table_meta)?;
    write_csv(&dir.join("results.csv"), &rows, &table_meta)?;
    crate::page::write_page(dir, &rows, &page)?;
    Ok(Merged {
        shards: n,
        cases: total,
        table,
    })
}
