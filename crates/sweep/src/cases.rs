//! The cases of a sweep: deterministic ids and values, their scenarios, validation before
//! anything runs, the sweep's fingerprint and the shards.
//!
//! Case `id` (0-based) is the grid point `id / n` (first axis slowest, as written) and
//! the random draw `id % n` (`n = 1` without `[random]`). A draw's values depend only on
//! the seed, the draw's index and the field's position in `[random]` (SplitMix64, defined
//! here bit by bit), so the same file gives the same cases on any machine and every grid
//! point sees the same draws.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use sim::Scenario;

use crate::spec::{Dist, Spec};
use crate::SweepError;

/// One case: its id and the value of every swept field, in [`Spec::fields`] order.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub id: u64,
    pub values: Vec<(String, toml::Value)>,
}

impl Case {
    /// The overrides of this case, as `--set` arguments (`FIELD=VALUE`, VALUE in TOML).
    pub fn sets(&self) -> Vec<String> {
        self.values
            .iter()
            .map(|(f, v)| format!("{f}={v}"))
            .collect()
    }

    /// The base with this case's overrides applied (not validated).
    pub fn scenario(&self, base: &Scenario) -> Result<Scenario, sim::ScenarioError> {
        let mut sc = base.clone();
        for s in self.sets() {
            sc.apply_set(&s)?;
        }
        Ok(sc)
    }
}

/// Sweeps of at most this many cases are checked whole before anything runs (some 0.1 ms
/// a case); a larger one has a sample checked first ([`Spec::sample_ids`]) and each other
/// case checked as it runs, so it starts at once.
pub const CHECK_ALL_UP_TO: u64 = 4096;

/// Sweeps of at most this many cases keep the fingerprint of every case's overrides that
/// earlier versions wrote (their journals and tables resume and merge as before); a
/// larger one's is of the sweep's definition, found without enumerating its cases.
pub const CASE_FINGERPRINT_UP_TO: u64 = 100_000;

impl Spec {
    /// How many cases the sweep holds.
    pub fn case_count(&self) -> u64 {
        let grid: u64 = self.axes.iter().map(|a| a.values.len()).product();
        grid * self.random.as_ref().map_or(1, |r| r.n)
    }

    /// Case `id` (< [`Spec::case_count`]): found from the id alone (mixed radix over the
    /// axes, the last fastest, then the draw).
    pub fn case(&self, id: u64) -> Case {
        let n = self.random.as_ref().map_or(1, |r| r.n);
        let (mut grid, draw) = (id / n, id % n);
        let mut values = vec![(String::new(), toml::Value::Integer(0)); self.axes.len()];
        // Last axis fastest: peel indices off from the end.
        for (k, axis) in self.axes.iter().enumerate().rev() {
            let len = axis.values.len();
            let i = grid % len;
            grid /= len;
            values[k] = (axis.field.clone(), axis.values.get(i));
        }
        if let Some(r) = &self.random {
            for (k, f) in r.fields.iter().enumerate() {
                values.push((f.field.clone(), draw_value(r.seed, draw, k as u64, f.dist)));
            }
        }
        Case { id, values }
    }

    /// Every case, in id order.
    pub fn cases(&self) -> Vec<Case> {
        (0..self.case_count()).map(|id| self.case(id)).collect()
    }

    /// Checks the values of every axis (and each `[random]` field's bounds) on the base
    /// scenario: a field that does not exist or a value of the wrong type is an error of
    /// the sweep file, located at the value. An axis of more than 64 values has its first,
    /// last and 14 spread between checked (a generated axis has one type throughout; a
    /// long list's other values are checked with their cases).
    pub fn check_fields(&self) -> Result<(), SweepError> {
        let located = |line: usize, field: String, e: sim::ScenarioError| SweepError::Spec {
            file: self.file(),
            line: Some(line),
            field,
            message: e.message,
        };
        for axis in &self.axes {
            for i in spread(axis.values.len(), 64, 16) {
                let v = axis.values.get(i);
                let mut sc = self.base.clone();
                sc.apply_set(&format!("{}={v}", axis.field)).map_err(|e| {
                    located(
                        axis.values.line(i),
                        format!("axes.\"{}\"[{i}]", axis.field),
                        e,
                    )
                })?;
            }
        }
        if let Some(r) = &self.random {
            for f in &r.fields {
                let (a, b) = match f.dist {
                    Dist::Uniform(a, b) => (toml::Value::Float(a), toml::Value::Float(b)),
                    Dist::UniformInt(a, b) => (toml::Value::Integer(a), toml::Value::Integer(b)),
                };
                for v in [a, b] {
                    let mut sc = self.base.clone();
                    sc.apply_set(&format!("{}={v}", f.field))
                        .map_err(|e| located(f.line, format!("random.\"{}\"", f.field), e))?;
                }
            }
        }
        Ok(())
    }

    /// The cases of `shard` (all, unsharded) checked before a sweep runs: every one when
    /// there are at most [`CHECK_ALL_UP_TO`], else the first, the last and 14 drawn
    /// between (the same ones every time), in id order.
    pub fn sample_ids(&self, shard: Option<Shard>) -> Vec<u64> {
        let (offset, step) = shard.map_or((0, 1), |s| (s.k - 1, s.n));
        let len = shard_len(self.case_count(), shard);
        let picks: Vec<u64> = if len <= CHECK_ALL_UP_TO {
            (0..len).collect()
        } else {
            let mut v = vec![0, len - 1];
            let mut x = 0x5eed_u64;
            for _ in 0..14 {
                x = splitmix64(x);
                v.push(x % len);
            }
            v.sort_unstable();
            v.dedup();
            v
        };
        picks.into_iter().map(|i| offset + i * step).collect()
    }

    /// Builds and validates every case of `ids` before anything runs, on all cores: the
    /// fields first ([`Spec::check_fields`], an error of the file), then each case as
    /// [`Checker::check`] does. Returns, per case, `Ok` or the one-line reason it is
    /// invalid.
    pub fn prepare(&self, ids: &[u64]) -> Result<Vec<Result<(), String>>, SweepError> {
        self.check_fields()?;
        let checker = Checker::new(self);
        Ok(ids.par_iter().map(|&id| checker.check(id)).collect())
    }

    /// A fingerprint of what the sweep computes: the base scenario (every field) and its
    /// cases. A folder of results belongs to one fingerprint; resuming or merging with
    /// another is refused. Up to [`CASE_FINGERPRINT_UP_TO`] cases, of every case's
    /// overrides; above, of the axes' and `[random]`'s definitions (a range as its ends,
    /// not its values), so it costs nothing however many cases there are.
    pub fn fingerprint(&self) -> String {
        let mut h = Fnv::new();
        h.write(self.base.to_toml_string().as_bytes());
        h.write(self.base.urdf_location().as_bytes());
        if self.case_count() <= CASE_FINGERPRINT_UP_TO {
            for id in 0..self.case_count() {
                h.write(&id.to_le_bytes());
                for s in self.case(id).sets() {
                    h.write(s.as_bytes());
                    h.write(&[0]);
                }
            }
            return format!("{:016x}", h.0);
        }
        h.write(b"definition 2\0");
        h.write(&self.case_count().to_le_bytes());
        for a in &self.axes {
            h.write(a.field.as_bytes());
            h.write(&[0]);
            match &a.values {
                crate::spec::Values::List { values, .. } => {
                    for v in values {
                        h.write(v.to_string().as_bytes());
                        h.write(&[0]);
                    }
                }
                crate::spec::Values::Range { first, count, .. } => {
                    h.write(format!("range {first} {count}\0").as_bytes());
                }
                crate::spec::Values::Steps {
                    from, to, steps, ..
                } => {
                    h.write(format!("steps {from:?} {to:?} {steps}\0").as_bytes());
                }
            }
        }
        if let Some(r) = &self.random {
            h.write(format!("random {} {}\0", r.n, r.seed).as_bytes());
            for f in &r.fields {
                h.write(format!("{} {:?}\0", f.field, f.dist).as_bytes());
            }
        }
        format!("{:016x}", h.0)
    }
}

/// How many of `total` cases `shard` holds.
pub fn shard_len(total: u64, shard: Option<Shard>) -> u64 {
    match shard {
        None => total,
        Some(s) => (total + s.n - s.k) / s.n,
    }
}

/// Indices `0..len`: all of them when at most `all_up_to`, else `picks` spread evenly
/// with both ends.
fn spread(len: u64, all_up_to: u64, picks: u64) -> Vec<u64> {
    if len <= all_up_to {
        return (0..len).collect();
    }
    let mut v: Vec<u64> = (0..picks).map(|k| k * (len - 1) / (picks - 1)).collect();
    v.dedup();
    v
}

/// Checks one case as `safetrack run` would check it before running: its scenario built
/// (`Scenario::validate`) and, against its robot, the joint counts, the contact frame and
/// the stability check. The robot is loaded once per distinct `[robot]` section, shared by
/// the threads.
pub struct Checker<'a> {
    spec: &'a Spec,
    models: Mutex<HashMap<String, Arc<Result<dynamics::Model, String>>>>,
}

impl<'a> Checker<'a> {
    pub fn new(spec: &'a Spec) -> Checker<'a> {
        Checker {
            spec,
            models: Mutex::new(HashMap::new()),
        }
    }

    /// `Ok`, or the one-line reason case `id` is invalid.
    pub fn check(&self, id: u64) -> Result<(), String> {
        let sc = self
            .spec
            .case(id)
            .scenario(&self.spec.base)
            .map_err(|e| e.to_string())?;
        sc.validate().map_err(|e| e.to_string())?;
        let key = robot_key(&sc);
        let model = {
            let mut models = self.models.lock().unwrap_or_else(|p| p.into_inner());
            models
                .entry(key)
                .or_insert_with(|| Arc::new(sim::load_model(&sc).map_err(|e| e.to_string())))
                .clone()
        };
        let model = model.as_ref().as_ref().map_err(Clone::clone)?;
        let frames: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        sc.validate_for_model(model.dof(), &frames)
            .map_err(|e| e.to_string())?;
        sim::stability::check_before_run(model, &sc).map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// The robot section and where its URDF resolves: cases sharing it share a model.
fn robot_key(sc: &Scenario) -> String {
    format!("{:?}|{}", sc.robot, sc.urdf_location())
}

/// Shard `k` of `n` (1-based) holds the cases whose id is `k − 1` modulo `n`: round robin,
/// so neighbouring (similar, similarly long) cases spread over the shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    pub fn holds(&self, id: u64) -> bool {
        id % self.n == self.k - 1
    }

    /// `DIR/shards/K-of-N` file stem.
    pub fn stem(&self) -> String {
        format!("{}-of-{}", self.k, self.n)
    }

    /// Parses `K/N` (1 ≤ K ≤ N).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard {s}: expected K/N, e.g. 3/8, or auto"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("--shard {s}: K is not a positive integer"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("--shard {s}: N is not a positive integer"))?;
        Shard::new(k, n).map_err(|e| format!("--shard {s}: {e}"))
    }

    pub fn new(k: u64, n: u64) -> Result<Shard, String> {
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard {k} of {n}: K must be from 1 to N"));
        }
        Ok(Shard { k, n })
    }

    /// The shard of this task of a job array: Slurm's `SLURM_ARRAY_TASK_ID` counted from
    /// `SLURM_ARRAY_TASK_MIN` among `SLURM_ARRAY_TASK_COUNT` tasks, or Kubernetes'
    /// `JOB_COMPLETION_INDEX` (0-based) among `shards` (`--shards N`).
    pub fn from_env(
        get: impl Fn(&str) -> Option<String>,
        shards: Option<u64>,
    ) -> Result<Shard, String> {
        let int =
            |name: &str| -> Result<Option<u64>, String> {
                match get(name) {
                    None => Ok(None),
                    Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
                        format!("--shard auto: {name}={v} is not a non-negative integer")
                    }),
                }
            };
        if let Some(id) = int("SLURM_ARRAY_TASK_ID")? {
            let min = int("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let count = int("SLURM_ARRAY_TASK_COUNT")?.ok_or(
                "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not",
            )?;
            if let Some(n) = shards {
                if n != count {
                    return Err(format!(
                        "--shard auto: --shards {n} but the Slurm array has {count} tasks"
                    ));
                }
            }
            if id < min || id - min >= count {
                return Err(format!(
                    "--shard auto: SLURM_ARRAY_TASK_ID={id} is not within {count} tasks from {min} \
                     (the array must be contiguous, e.g. --array=1-{count})"
                ));
            }
            return Shard::new(id - min + 1, count).map_err(|e| format!("--shard auto: {e}"));
        }
        if let Some(index) = int("JOB_COMPLETION_INDEX")? {
            let n = shards.ok_or(
                "--shard auto: JOB_COMPLETION_INDEX is set; give the job's completions as --shards N",
            )?;
            if index >= n {
                return Err(format!(
                    "--shard auto: JOB_COMPLETION_INDEX={index} but --shards {n}"
                ));
            }
            return Shard::new(index + 1, n).map_err(|e| format!("--shard auto: {e}"));
        }
        Err(
            "--shard auto: neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor \
             JOB_COMPLETION_INDEX (a Kubernetes indexed job) is set"
                .into(),
        )
    }
}

/// The value of `[random]` field number `field` in draw `draw`.
fn draw_value(seed: u64, draw: u64, field: u64, dist: Dist) -> toml::Value {
    let bits = splitmix64(splitmix64(splitmix64(seed) ^ draw) ^ field);
    match dist {
        Dist::Uniform(a, b) => {
            // 53 random bits: u uniform on [0, 1).
            let u = (bits >> 11) as f64 / (1u64 << 53) as f64;
            toml::Value::Float(a + (b - a) * u)
        }
        Dist::UniformInt(a, b) => {
            let span = (b as i128 - a as i128 + 1) as u128;
            // Multiply-shift: uniform up to a bias below 2⁻⁶⁴ · span.
            let off = ((bits as u128 * span) >> 64) as i128;
            toml::Value::Integer((a as i128 + off) as i64)
        }
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a fixed function, so draws never change with a
/// library version.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// FNV-1a, 64 bits: a fixed hash for the fingerprint.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // The first outputs of the reference generator seeded with 0 (state advanced by
        // the golden gamma before mixing), from the published C code.
        let mut state = 0u64;
        let mut next = || {
            let out = splitmix64(state);
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            out
        };
        assert_eq!(next(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(next(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(next(), 0x06c4_5d18_8009_454f);
    }

    #[test]
    fn shard_from_slurm_and_kubernetes() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let s = Shard::from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "7"),
                ("SLURM_ARRAY_TASK_MIN", "5"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ]),
            None,
        )
        .unwrap();
        assert_eq!(s, Shard { k: 3, n: 4 });
        let s = Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "0")]), Some(3)).unwrap();
        assert_eq!(s, Shard { k: 1, n: 3 });
        assert!(Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "3")]), Some(3)).is_err());
        assert!(Shard::from_env(env(&[]), Some(3)).is_err());
        assert!(Shard::parse("0/3").is_err());
        assert!(Shard::parse("4/3").is_err());
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { k: 2, n: 3 });
    }
}
