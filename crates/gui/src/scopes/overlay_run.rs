//! A run drawn faintly beside the live one in the scopes (as Simulink's Data Inspector
//! overlays runs): a run folder's `log.csv`, as `safetrack run` writes it, or the live run
//! kept at some instant. Its columns are matched by name with the ones the live scopes
//! draw (`kinds::Series::column`); a column the run does not have is not drawn.

use std::path::Path;

use eframe::egui::Color32;

use super::kinds::{LogColumn, ScopeKind, Series, Source};
use super::reduce;

/// The log columns the scopes can draw, by name or prefix (`u_` for `u_JOINT`); the
/// others are not kept (a 5 s seed log has ~130 columns, the scopes read ~40).
const DRAWN: [&str; 6] = [
    "t",
    "s",
    "fs",
    "normal_force",
    "normal_force_estimate",
    "tau_ext_norm",
];
const DRAWN_PREFIXES: [&str; 6] = [
    "q_",
    "q_des_",
    "u_",
    "tau_ext_",
    "pfl_speed_",
    "pfl_permissible_",
];

/// A new [`OverlayRun::id`].
fn next_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

fn drawn(name: &str) -> bool {
    DRAWN.contains(&name) || DRAWN_PREFIXES.iter().any(|p| name.starts_with(p))
}

/// The overlaid run: its name (the folder's, e.g. `scaling_off`), its time column (s,
/// non-decreasing) and the columns the scopes can draw, each as long as `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayRun {
    /// Unique to each run read or kept in this process: what the scopes' caches key on
    /// (an address could be reused by the next run loaded after the last was dropped).
    pub id: u64,
    pub name: String,
    pub t: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

impl OverlayRun {
    /// Column `name`, if the run has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The names of the columns kept.
    pub fn column_names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|(n, _)| n.as_str())
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Index of the row nearest to `t` (s), if any.
    pub fn index_at(&self, t: f64) -> Option<usize> {
        super::nearest(&self.t, t)
    }

    /// The live run's log as the loop holds it (`sim::Simulation::log`), named `name`.
    pub fn from_log(name: &str, log: &sim::Log) -> Result<Self, String> {
        let t_index = log
            .column_index("t")
            .ok_or_else(|| "the run's log has no t column".to_owned())?;
        let columns = (log.columns().iter().enumerate())
            .filter(|(i, n)| *i != t_index && drawn(n))
            .map(|(i, n)| (n.clone(), log.column(i).collect()))
            .collect();
        let run = Self {
            id: next_id(),
            name: name.to_owned(),
            t: log.column(t_index).collect(),
            columns,
        };
        if run.is_empty() {
            return Err("the run has no ticks yet: nothing to keep".into());
        }
        Ok(run)
    }

    /// `DIR/log.csv` (a folder `safetrack run` or the window's Export wrote; a path to the
    /// CSV itself is taken too). Every error names the file and, for a bad row, its line.
    pub fn load(path: &Path) -> Result<Self, String> {
        let file = if path.is_dir() {
            path.join("log.csv")
        } else {
            path.to_path_buf()
        };
        let text = std::fs::read_to_string(&file)
            .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        // The run's name is its folder's ("scaling_off" of safetrack-out/scaling_off).
        let folder = if path.is_dir() {
            Some(path)
        } else {
            file.parent()
        };
        let name = folder.and_then(|d| d.file_name()).map_or_else(
            || file.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        Self::parse(&name, &text).map_err(|e| format!("{}: {e}", file.display()))
    }

    /// A `log.csv`'s text: a header of column names, then rows of numbers (`NaN` where a
    /// value was not defined, as the log writes it).
    pub fn parse(name: &str, text: &str) -> Result<Self, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or("the file is empty (no header)")?;
        let header: Vec<&str> = header
            .split(',')
            .map(|h| h.trim().trim_matches('"'))
            .collect();
        let t_index = header
            .iter()
            .position(|&h| h == "t")
            .ok_or("the header has no t column (not a safetrack log.csv?)")?;
        let kept: Vec<usize> = (0..header.len())
            .filter(|&i| i != t_index && drawn(header[i]))
            .collect();
        let mut t = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); kept.len()];
        let mut fields = Vec::with_capacity(header.len());
        for (n, line) in lines {
            let line_no = n + 1;
            fields.clear();
            fields.extend(line.split(',').map(str::trim));
            if fields.len() != header.len() {
                return Err(format!(
                    "line {line_no} has {} fields, the header {}",
                    fields.len(),
                    header.len()
                ));
            }
            let number = |i: usize| -> Result<f64, String> {
                fields[i].parse::<f64>().map_err(|_| {
                    format!(
                        "line {line_no}, column {}: \"{}\" is not a number",
                        header[i], fields[i]
                    )
                })
            };
            let time = number(t_index)?;
            if !time.is_finite() {
                return Err(format!("line {line_no}: t is {time}"));
            }
            if t.last().is_some_and(|&last| time < last) {
                return Err(format!("line {line_no}: t goes back in time ({time} s)"));
            }
            t.push(time);
            for (column, &i) in values.iter_mut().zip(&kept) {
                column.push(number(i)?);
            }
        }
        if t.is_empty() {
            return Err("no rows after the header".into());
        }
        let columns = kept
            .iter()
            .map(|&i| header[i].to_owned())
            .zip(values)
            .collect();
        Ok(Self {
            id: next_id(),
            name: name.to_owned(),
            t,
            columns,
        })
    }
}

/// A live series' column in the overlaid run, if the run has it (a column the run does
/// not have is not drawn).
pub fn source<'a>(run: &'a OverlayRun, column: Option<&LogColumn>) -> Option<Source<'a>> {
    match column? {
        LogColumn::Name(n) => run.column(n).map(Source::Scalar),
        LogColumn::Difference(a, b) => Some(Source::Differences(run.column(a)?, run.column(b)?)),
    }
}

/// The overlaid run's line of a live series: the series' colour at a third of its
/// strength, so the live line stays the one read.
pub fn faint(color: Color32) -> Color32 {
    color.gamma_multiply(0.4)
}

/// The overlaid series of one scope (index into the live series, and its values), in the
/// live series' order: the measured ones, not the dashed references (the fn estimate, the
/// desired q, the permissible speed), whose faint copies and legend entries made the
/// force scope's legend three rows deep at 1024×640.
pub fn matched<'a>(run: &'a OverlayRun, series: &[Series<'_>]) -> Vec<(usize, Source<'a>)> {
    (series.iter().enumerate())
        .filter(|(_, s)| !s.reference)
        .filter_map(|(k, s)| Some((k, source(run, s.column.as_ref())?)))
        .collect()
}

/// What a scope's overlaid traces were reduced for: the run, the scope's kind, the time
/// span (s), the columns and the pixel grid. While it holds, the traces are reused, so a
/// paused window does not reduce the overlaid run again every frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheKey {
    /// [`OverlayRun::id`].
    pub run: u64,
    pub kind: ScopeKind,
    pub span: [f64; 2],
    pub columns: usize,
    pub grid: Option<reduce::PixelGrid>,
    pub fs_scale: f64,
}

/// A reduced trace: the points drawn (s, value) and the width of the columns they were
/// reduced to (s; `None`: the rows themselves).
pub type Trace = (Vec<[f64; 2]>, Option<f64>);

/// One scope's overlaid traces (points drawn, (s, value), and the width of the columns
/// they were reduced to, s, `None` for the rows themselves), the rows of the run they
/// cover, and what they were made for.
#[derive(Clone, Debug, Default)]
pub struct OverlayCache {
    pub key: Option<CacheKey>,
    pub rows: std::ops::Range<usize>,
    pub traces: Vec<Trace>,
}

impl OverlayCache {
    /// The traces of `sources` over `key.span`, reduced as the live ones are (one column
    /// per pixel, each drawn from its min to its max on a pixel centre), or the ones kept
    /// when `key` is the last one's. `scales[k]` multiplies source k (fs's axis factor).
    pub fn traces(
        &mut self,
        run: &OverlayRun,
        key: CacheKey,
        sources: &[(Source<'_>, f64)],
    ) -> (std::ops::Range<usize>, &[Trace]) {
        if self.key != Some(key) || self.traces.len() != sources.len() {
            let [a, b] = key.span;
            let start = run.t.partition_point(|&t| t < a);
            let end = run.t.partition_point(|&t| t <= b).max(start);
            self.rows = start..end;
            self.traces = (sources.iter())
                .map(|(src, scale)| {
                    let mut e = reduce::envelope(
                        &run.t,
                        |i| scale * src.at(i),
                        start..end,
                        a,
                        b,
                        key.columns,
                    );
                    if let Some(grid) = &key.grid {
                        reduce::place_on_pixels(&mut e, grid);
                    }
                    (reduce::trace(&e), e.width)
                })
                .collect();
            self.key = Some(key);
        }
        (self.rows.clone(), &self.traces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_log_and_keeps_the_drawn_columns() {
        let text = "t,s,fs,in_contact,normal_force,u_j0,q_j0,force_x\n\
                    0.000,0,1,0,0.5,1.5,0.1,7\n0.001,0.001,1,1,NaN,-2,0.2,8\n";
        let run = OverlayRun::parse("scaling_off", text).unwrap();
        assert_eq!(run.t, vec![0.0, 0.001]);
        assert_eq!(run.column("u_j0"), Some(&[1.5, -2.0][..]));
        assert!(run.column("normal_force").unwrap()[1].is_nan());
        assert_eq!(run.column("force_x"), None, "not drawn, not kept");
        assert_eq!(run.column("in_contact"), None);
        assert_eq!(run.index_at(0.0008), Some(1));
    }

    #[test]
    fn bad_files_say_where_and_what() {
        let err = |text: &str| OverlayRun::parse("x", text).unwrap_err();
        assert!(err("").contains("empty"));
        assert!(err("a,b\n1,2\n").contains("no t column"));
        assert!(err("t,s\n").contains("no rows"));
        assert_eq!(err("t,s\n0,1\n0.1\n"), "line 3 has 1 fields, the header 2");
        assert_eq!(
            err("t,s\n0,1\n0.1,one\n"),
            "line 3, column s: \"one\" is not a number"
        );
        assert!(err("t,s\n0.2,1\n0.1,1\n").contains("line 3: t goes back"));
        let missing = OverlayRun::load(Path::new("/nonexistent/safetrack-run")).unwrap_err();
        assert!(
            missing.starts_with("cannot read /nonexistent/safetrack-run/log.csv")
                || missing.starts_with("cannot read /nonexistent/safetrack-run:"),
            "{missing}"
        );
    }

    #[test]
    fn the_cache_keeps_the_reduction_while_the_view_holds() {
        let t: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = (0..5000).map(|i| ((i * 7919) % 1000) as f64).collect();
        let run = OverlayRun {
            id: 7,
            name: "r".into(),
            t: t.clone(),
            columns: vec![("normal_force".into(), v.clone())],
        };
        let src = [(Source::Scalar(run.column("normal_force").unwrap()), 1.0)];
        let key = CacheKey {
            run: 1,
            kind: ScopeKind::NormalForce,
            span: [0.0, 5.0],
            columns: 300,
            grid: None,
            fs_scale: 1.0,
        };
        let mut cache = OverlayCache::default();
        let (rows, first) = cache.traces(&run, key, &src);
        assert_eq!(rows, 0..5000);
        let first = first.to_vec();
        let e = reduce::envelope(&t, |i| v[i], 0..5000, 0.0, 5.0, 300);
        assert_eq!(
            first,
            vec![(reduce::trace(&e), e.width)],
            "reduced as the live ones"
        );
        // The same view: the traces kept, not reduced again (a changed run under the same
        // key would show otherwise).
        let other = OverlayRun {
            columns: vec![("normal_force".into(), vec![0.0; 5000])],
            ..run.clone()
        };
        let zeros = [(Source::Scalar(other.column("normal_force").unwrap()), 1.0)];
        assert_eq!(cache.traces(&other, key, &zeros).1, &first[..]);
        // A new span is reduced anew.
        let moved = CacheKey {
            span: [1.0, 6.0],
            ..key
        };
        let (rows, again) = cache.traces(&other, moved, &zeros);
        assert_eq!(rows, 1000..5000);
        assert!(again[0].0.iter().all(|p| p[1] == 0.0));
    }

    #[test]
    fn a_folder_gives_its_name_and_the_live_log_converts() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let sc = sim::Scenario::from_file(root.join("scenarios/chest.toml")).unwrap();
        let mut simulation = sim::Simulation::new(&sc).unwrap();
        for _ in 0..20 {
            simulation.tick();
        }
        let run = OverlayRun::from_log("kept", simulation.log()).unwrap();
        assert_eq!(run.len(), simulation.log().rows());
        assert!(run.column("pfl_speed_chest").is_some());
        assert!(run.column("pfl_permissible_chest").is_some());
        let dir = std::env::temp_dir().join(format!("safetrack-overlay-{}", std::process::id()));
        let run_dir = dir.join("scaling_off");
        std::fs::create_dir_all(&run_dir).unwrap();
        std::fs::write(run_dir.join("log.csv"), "t,fs\n0,1\n0.001,0.5\n").unwrap();
        let loaded = OverlayRun::load(&run_dir).unwrap();
        assert_eq!(loaded.name, "scaling_off");
        assert_eq!(loaded.column("fs"), Some(&[1.0, 0.5][..]));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
