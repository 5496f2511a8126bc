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

use crate::spec::{set_key, Axis};
use crate::SweepError;
use granlift_engine::Config;
use serde::Serialize;
use serde_json::Value;

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Task {
    /// Index in the task order.
    pub id: usize,
    /// Stable name (the run's directory name).
    pub name: String,
    /// Index of the grid point.
    pub point: usize,
    /// Name of the grid point.
    pub point_name: String,
    /// Ensemble member (≥ 1).
    pub member: u64,
    /// The run's `system.seed`.
    pub seed: u64,
    /// The axis values of the point, `(key, value)` in axis order.
    pub params: Vec<(String, Value)>,
    /// The complete, validated run configuration.
    pub config: Config,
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

/// The tasks of a grid of `axes` and an ensemble of `members` over the base document.
pub(crate) fn expand(
    base: &Value,
    base_seed: u64,
    axes: &[Axis],
    members: &[u64],
) -> Result<Vec<Task>, SweepError> {
    let keys: Vec<&str> = axes
        .iter()
        .flat_map(|a| a.keys.iter().map(String::as_str))
        .collect();
    let label = labels(&keys);
    let points: usize = axes.iter().map(|a| a.values.len()).product();
    // Each point: its parameters, name and configuration (the seed is left to the member).
    type Point = (Vec<(String, Value)>, String, Config);
    let mut grid: Vec<Point> = Vec::with_capacity(points);
    for p in 0..points {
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
        let mut doc = base.clone();
        for (k, v) in &params {
            set_key(&mut doc, k, v).map_err(|reason| SweepError::Invalid {
                key: format!("axes.\"{k}\""),
                reason,
            })?;
        }
        let place = || {
            let set: Vec<String> = params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            format!("point {name} ({})", set.join(", "))
        };
        let cfg = Config::from_value(doc).map_err(|source| SweepError::Config {
            place: place(),
            source,
        })?;
        cfg.validate().map_err(|source| SweepError::Config {
            place: place(),
            source,
        })?;
        if let Some(q) = grid.iter().position(|g| g.1 == name) {
            return Err(SweepError::Invalid {
                key: "axes".into(),
                reason: format!(
                    "points {q} and {p} have the same name `{name}` (repeated axis values?)"
                ),
            });
        }
        grid.push((params, name, cfg));
    }
    let mut tasks = Vec::with_capacity(points * members.len());
    for (m, &member) in members.iter().enumerate() {
        let seed = member_seed(base_seed, member);
        for (p, (params, point_name, cfg)) in grid.iter().enumerate() {
            let mut config = cfg.clone();
            config.system.seed = seed;
            tasks.push(Task {
                id: m * points + p,
                name: bounded(format!("{point_name}_member={member}")),
                point: p,
                point_name: point_name.clone(),
                member,
                seed,
                params: params.clone(),
                config,
            });
        }
    }
    Ok(tasks)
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
        assert_eq!(phi, s.tasks()[3].config.obstacle.phi);
        assert_eq!(s.tasks()[6].seed, member_seed(1, 7));
        assert_eq!(s.tasks()[6].config.system.seed, member_seed(1, 7));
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
