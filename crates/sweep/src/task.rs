//! The task list of a sweep: one task per (grid point, ensemble member), each a complete run
//! configuration with a stable identity.
//!
//! - **Order.** Grid points are numbered in row-major order of the axes as written (the first
//!   axis varies slowest, the last fastest); task `id = m·P + p` for the `m`-th member (from 0)
//!   of the ensemble and point `p` of `P`. All points of the first member come first, so
//!   adding members to a sweep keeps the ids of the tasks it had.
//! - **Names.** A point's name joins `key=value` for every axis key, with `_` between them
//!   (the key is its last component, `phi` for `obstacle.phi`, unless two axes would then share
//!   a name, in which case the full key), values written exactly (the shortest decimal that
//!   reads back to the same number; characters other than letters, digits, `.`, `+`, `-` as
//!   `%XX`). A point without axes is named `base`. A task's name is its point's name followed by
//!   `_member=M`. A name longer than 200 bytes keeps its first 180 and ends in `~` and the
//!   16 hex digits of its 64-bit FNV-1a hash. Names depend on the parameters and the member
//!   only, so a task means the same run on every machine and at every rerun.
//! - **Seeds.** Member `M` runs with `system.seed = member_seed(S, M)` where `S` is the base
//!   config's `system.seed` ([`member_seed`]).

use crate::spec::{set_key, Grid, GridSpec, Point};
use crate::SweepError;
use granlift_runfile::RunFile;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Task {
    /// Index in the task order.
    pub id: usize,
    /// Stable name (the run's directory name).
    pub name: String,
    /// The grid it was first listed in (`None` in a sweep without `[[grid]]`).
    pub grid: Option<String>,
    /// Index of that grid point among all points of the sweep.
    pub point: usize,
    /// Name of the grid point within its grid.
    pub point_name: String,
    /// Ensemble member (≥ 1).
    pub member: u64,
    /// The run's `system.seed`.
    pub seed: u64,
    /// The axis values of the point, `(key, value)` in axis order.
    pub params: Vec<(String, Value)>,
    /// The complete, validated run: the engine's configuration and the output switches
    /// (serialised as one document, as a run file).
    pub config: RunFile,
}

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijection of `u64` that mixes
/// every input bit into every output bit.
fn mix(z: u64) -> u64 {
    let z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    let z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of ensemble member `member` of a sweep whose base seed is `base`:
/// `mix(mix(base) + member)` with SplitMix64's output function `mix` and wrapping addition.
/// Distinct members of one base seed always get distinct seeds (`mix` is a bijection), and
/// the seeds of different base seeds do not line up (member 2 of base 1 is not member 1 of
/// base 2).
///
/// ```
/// use granlift_sweep::task::member_seed;
/// assert_eq!(member_seed(1, 1), 0xd9bf_17d1_13f3_8956);
/// assert_ne!(member_seed(1, 2), member_seed(2, 1));
/// ```
pub fn member_seed(base: u64, member: u64) -> u64 {
    mix(mix(base).wrapping_add(member))
}

/// A value as written in a name.
fn value_text(v: &Value) -> String {
    let raw = match v {
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.to_string(),
            (_, Some(u), _) => u.to_string(),
            (_, _, Some(f)) => f.to_string(),
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Bool(b) => b.to_string(),
        other => other.to_string(),
    };
    let mut out = String::with_capacity(raw.len());
    for b in raw.bytes() {
        if b.is_ascii_alphanumeric() || b"+-.".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// 64-bit FNV-1a.
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

const MAX_NAME: usize = 200;

fn bounded(name: String) -> String {
    if name.len() <= MAX_NAME {
        return name;
    }
    format!("{}~{:016x}", &name[..180], fnv1a(&name))
}

/// The label of each axis key in names: its last component unless that is ambiguous.
fn labels(keys: &[&str]) -> Vec<String> {
    let short = |k: &str| k.rsplit('.').next().unwrap_or(k).to_string();
    keys.iter()
        .map(|k| {
            let s = short(k);
            if keys.iter().filter(|o| short(o) == s).count() > 1 {
                k.to_string()
            } else {
                s
            }
        })
        .collect()
}

/// The points and tasks of the grids. Task order: the first member of every grid (grids in
/// order, points in order), then the second, and so on; a task whose configuration equals an
/// earlier task's is that task.
pub(crate) fn expand(
    specs: &[GridSpec],
    first_member: &Value,
) -> Result<(Vec<Grid>, Vec<Task>), SweepError> {
    // Each grid's points, with the configuration of each (the seed left to the member).
    let mut grids = Vec::with_capacity(specs.len());
    let mut configs: Vec<Vec<RunFile>> = Vec::with_capacity(specs.len());
    let mut index = 0;
    for spec in specs {
        let (points, cfgs) = grid_points(spec, &mut index)?;
        grids.push(Grid {
            name: spec.name.clone(),
            axes: spec.axes.clone(),
            members: spec.members.clone(),
            points,
        });
        configs.push(cfgs);
    }
    let mut tasks: Vec<Task> = Vec::new();
    let mut by_config: BTreeMap<String, usize> = BTreeMap::new();
    let rounds = specs.iter().map(|s| s.members.len()).max().unwrap_or(0);
    for m in 0..rounds {
        for (g, spec) in specs.iter().enumerate() {
            let Some(&member) = spec.members.get(m) else {
                continue;
            };
            let base_seed = configs[g].first().map_or(0, |c| c.engine.system.seed);
            let seed = member_seed(base_seed, member);
            for (p, point_config) in configs[g].iter().enumerate() {
                let mut config = point_config.clone();
                config.engine.system.seed = seed;
                if m == 0 {
                    config = with_output(config, first_member)?;
                }
                let key = serde_json::to_string(&config).unwrap_or_default();
                let point = &mut grids[g].points[p];
                if let Some(&id) = by_config.get(&key) {
                    point.tasks.push(id);
                    continue;
                }
                let id = tasks.len();
                let name = match &spec.name {
                    Some(g) => format!("{g}_{}_member={member}", point.name),
                    None => format!("{}_member={member}", point.name),
                };
                tasks.push(Task {
                    id,
                    name: bounded(name),
                    grid: spec.name.clone(),
                    point: point.index,
                    point_name: point.name.clone(),
                    member,
                    seed,
                    params: point.params.clone(),
                    config,
                });
                by_config.insert(key, id);
                point.tasks.push(id);
            }
        }
    }
    Ok((grids, tasks))
}

/// `config` with the `output` keys of `over` set.
fn with_output(config: RunFile, over: &Value) -> Result<RunFile, SweepError> {
    if over.as_object().is_none_or(|m| m.is_empty()) {
        return Ok(config);
    }
    let mut doc = config.to_value();
    let bad = |source| SweepError::Config {
        place: "first_member".into(),
        source,
    };
    for (section, keys) in over.as_object().into_iter().flatten() {
        for (k, v) in keys.as_object().into_iter().flatten() {
            set_key(&mut doc, &format!("{section}.{k}"), v).map_err(|reason| {
                SweepError::Invalid {
                    key: format!("first_member.{section}"),
                    reason,
                }
            })?;
        }
    }
    let c = RunFile::from_value(doc).map_err(bad)?;
    c.validate().map_err(|e| bad(e.into()))?;
    Ok(c)
}

/// The points of one grid (numbered from `*index` on) and their configurations.
fn grid_points(
    spec: &GridSpec,
    index: &mut usize,
) -> Result<(Vec<Point>, Vec<RunFile>), SweepError> {
    let axes = &spec.axes;
    let keys: Vec<&str> = axes
        .iter()
        .flat_map(|a| a.keys.iter().map(String::as_str))
        .collect();
    let label = labels(&keys);
    let count: usize = axes.iter().map(|a| a.values.len()).product();
    let mut points: Vec<Point> = Vec::with_capacity(count);
    let mut configs = Vec::with_capacity(count);
    // Names seen so far, to their point: a lookup, not a scan (planning stays linear).
    let mut named: std::collections::HashMap<String, usize> =
        std::collections::HashMap::with_capacity(count);
    for p in 0..count {
        let mut params = Vec::with_capacity(keys.len());
        let mut rest = p;
        let mut pos = vec![0; axes.len()];
        for (a, axis) in axes.iter().enumerate().rev() {
            pos[a] = rest % axis.values.len();
            rest /= axis.values.len();
        }
        for (a, axis) in axes.iter().enumerate() {
            for (k, key) in axis.keys.iter().enumerate() {
                params.push((key.clone(), axis.values[pos[a]][k].clone()));
            }
        }
        let name = if params.is_empty() {
            "base".to_string()
        } else {
            params
                .iter()
                .zip(&label)
                .map(|((_, v), l)| format!("{l}={}", value_text(v)))
                .collect::<Vec<_>>()
                .join("_")
        };
        let name = bounded(name);
        let mut doc = spec.base.clone();
        let in_grid = spec
            .name
            .as_ref()
            .map_or(String::new(), |g| format!(" of grid {g}"));
        for (k, v) in &params {
            set_key(&mut doc, k, v).map_err(|reason| SweepError::Invalid {
                key: format!("axes.\"{k}\""),
                reason,
            })?;
        }
        let place = || {
            let set: Vec<String> = params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            format!("point {name}{in_grid} ({})", set.join(", "))
        };
        let cfg = RunFile::from_value(doc).map_err(|source| SweepError::Config {
            place: place(),
            source,
        })?;
        cfg.validate().map_err(|source| SweepError::Config {
            place: place(),
            source: source.into(),
        })?;
        if let Some(&q) = named.get(&name) {
            return Err(SweepError::Invalid {
                key: "axes".into(),
                reason: format!(
                    "points {q} and {p}{in_grid} have the same name `{name}` (repeated axis values?)"
                ),
            });
        }
        named.insert(name.clone(), points.len());
        points.push(Point {
            index: *index,
            name,
            params,
            tasks: Vec::new(),
        });
        configs.push(cfg);
        *index += 1;
    }
    Ok((points, configs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Sweep;

    #[test]
    fn names_are_exact_stable_and_unique() {
        let s = Sweep::parse(
            r#"
            seeds = [3, 7]
            [axes]
            "obstacle.phi" = { from = -1.5707963267948966, to = 0.0, steps = 3 }
            "flow.boundary_y" = ["periodic", "walls"]
            "#,
            false,
        )
        .unwrap();
        let names: Vec<&str> = s.tasks().iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            names[0],
            "phi=-1.5707963267948966_boundary_y=periodic_member=3"
        );
        assert_eq!(
            names[3],
            "phi=-0.7853981633974483_boundary_y=walls_member=3"
        );
        assert_eq!(
            names[6],
            "phi=-1.5707963267948966_boundary_y=periodic_member=7"
        );
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        // The value in the name reads back to the value in the config.
        let phi: f64 = names[3][4..].split('_').next().unwrap().parse().unwrap();
        assert_eq!(phi, s.tasks()[3].config.engine.obstacle.phi);
        assert_eq!(s.tasks()[6].seed, member_seed(1, 7));
        assert_eq!(s.tasks()[6].config.engine.system.seed, member_seed(1, 7));
    }

    #[test]
    fn ambiguous_labels_use_the_full_key_and_long_names_are_bounded() {
        assert_eq!(
            labels(&["run.dt", "system.n", "a.dt"]),
            ["run.dt", "n", "a.dt"]
        );
        let long = "x".repeat(300);
        let b = bounded(long.clone());
        assert_eq!(b.len(), 197);
        assert_ne!(bounded(long + "y"), b);
        assert_eq!(value_text(&Value::from("a b/c")), "a%20b%2Fc");
    }

    #[test]
    fn seeds_are_a_pure_function_of_base_and_member() {
        // Pinned: the rule is part of the sweep file format (docs/sweeps.md).
        assert_eq!(member_seed(1, 1), 0xd9bf_17d1_13f3_8956);
        let seeds: std::collections::BTreeSet<u64> =
            (1..=1000).map(|m| member_seed(1, m)).collect();
        assert_eq!(seeds.len(), 1000);
    }
}
