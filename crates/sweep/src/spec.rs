//! The sweep file and its validation.
//!
//! ```toml
//! seeds = 20                      # ensemble members 1..=20, or an explicit list [3, 7]
//! [base]                          # any run config (docs/config.md)
//! run = { thermal_steps = 100000, measure_steps = 1000000 }
//! [axes]                          # config key = list of values, or a range
//! "obstacle.k" = [0.8, 0.5, 0.2]
//! "obstacle.phi" = { from = -1.5707963267948966, to = 0.0, steps = 11 }
//! zip = [["obstacle.a", "system.n"]]   # (top level) axes that vary together
//! ```
//!
//! - `seeds`: a count `S ≥ 1` (members `1..=S`) or a non-empty list of distinct members ≥ 1.
//!   The seed of each run is a function of `base.system.seed` and the member
//!   ([`crate::task::member_seed`]); `system.seed` cannot be an axis.
//! - `axes`: one entry per `section.key` of the run config. A list gives the values as they are
//!   (numbers, strings, booleans); `{ from, to, steps }` gives `steps ≥ 1` evenly spaced
//!   numbers, both ends included exactly: `from + (to − from)·i/(steps − 1)`, the last one `to`.
//!   The axes combine as a product in the order they are written, the first varying slowest.
//! - `zip`: groups of axes, each group varying together as one axis (all of equal length), at
//!   the place of the group's first axis.
//!
//! [`Sweep::new`] validates everything before any run starts: the keys, the values, and the
//! complete configuration of every grid point through the engine's own validation, so that
//! the error names the sweep key (or the config field) at fault.

use crate::task::{self, Task};
use crate::SweepError;
use granlift_runfile::RunFile;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

/// The sweep file as written: what `DIR/sweep.json` keeps (docs/sweeps.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Ensemble: a count or a list of members (see the module doc).
    #[serde(default = "one_member")]
    pub seeds: Value,
    /// The base run configuration (a document of the run config's sections).
    #[serde(default = "empty_table")]
    pub base: Value,
    /// The axes in the order written.
    #[serde(default)]
    pub axes: OrderedTable,
    /// Groups of axes that vary together.
    #[serde(default)]
    pub zip: Vec<Vec<String>>,
    /// Overrides of `output` keys for the runs of the first ensemble member only (e.g.
    /// `output.snapshot = true` to keep one snapshot per grid point).
    #[serde(default = "empty_table", skip_serializing_if = "is_empty_table")]
    pub first_member: Value,
    /// Several grids in one sweep (`[[grid]]`); then `axes` and `zip` belong to each grid.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grid: Vec<GridFile>,
}

/// One grid of a sweep of several (`[[grid]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    /// Name (letters, digits, `-`), unique in the sweep; prefixes its tasks' names.
    pub name: String,
    /// The grid's ensemble (default: the sweep's `seeds`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<Value>,
    /// Keys set over the sweep's base for this grid.
    #[serde(default = "empty_table", skip_serializing_if = "is_empty_table")]
    pub base: Value,
    /// The grid's axes in the order written.
    #[serde(default)]
    pub axes: OrderedTable,
    /// Groups of the grid's axes that vary together.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zip: Vec<Vec<String>>,
}

fn is_empty_table(v: &Value) -> bool {
    v.as_object().is_some_and(|m| m.is_empty())
}

fn one_member() -> Value {
    Value::from(1)
}

fn empty_table() -> Value {
    Value::Object(Default::default())
}

/// A table whose entries keep the order of the document (TOML tables and JSON objects are
/// unordered to most readers, but the order of the axes is the order of the tasks).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OrderedTable(pub Vec<(String, Value)>);

impl Serialize for OrderedTable {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

impl<'de> Deserialize<'de> for OrderedTable {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = OrderedTable;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table of config keys and their values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<OrderedTable, A::Error> {
                let mut out: Vec<(String, Value)> = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, Value>()? {
                    if out.iter().any(|(o, _)| *o == k) {
                        return Err(serde::de::Error::custom(format!("duplicate axis `{k}`")));
                    }
                    out.push((k, v));
                }
                Ok(OrderedTable(out))
            }
        }
        d.deserialize_map(V)
    }
}

impl SweepFile {
    /// Parses a TOML document.
    pub fn from_toml_str(s: &str) -> Result<Self, SweepError> {
        toml::from_str(s).map_err(|e| SweepError::Parse(e.to_string()))
    }

    /// Parses a JSON document.
    pub fn from_json_str(s: &str) -> Result<Self, SweepError> {
        serde_json::from_str(s).map_err(|e| SweepError::Parse(e.to_string()))
    }

    /// The canonical JSON form (what `DIR/sweep.json` holds); parses back to `self`.
    pub fn to_json(&self) -> String {
        // A struct of JSON values always serialises.
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// One axis of the grid: the keys it sets (one, or a zipped group) and, for each of its
/// values, the value of every key.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Config keys, `section.key`.
    pub keys: Vec<String>,
    /// `values[i][j]`: the value of `keys[j]` at position `i` of the axis.
    pub values: Vec<Vec<Value>>,
}

/// One point of a grid: its axis values and its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Index among all points of the sweep (grids in order).
    pub index: usize,
    /// Name (unique in its grid).
    pub name: String,
    /// `(key, value)` of each axis, in axis order.
    pub params: Vec<(String, Value)>,
    /// Ids of its tasks, in member order. A task whose configuration is the same as one of
    /// an earlier grid is that task (it runs once and counts in both grids).
    pub tasks: Vec<usize>,
}

/// One grid of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Its name; `None` for the one grid of a sweep without `[[grid]]`.
    pub name: Option<String>,
    /// Its axes, zipped groups as one axis, in order (first slowest).
    pub axes: Vec<Axis>,
    /// Its ensemble members.
    pub members: Vec<u64>,
    /// Its points, in row-major order of the axes.
    pub points: Vec<Point>,
}

impl Grid {
    /// The config keys of its axes, in order.
    pub fn axis_keys(&self) -> Vec<&str> {
        self.axes
            .iter()
            .flat_map(|a| a.keys.iter().map(String::as_str))
            .collect()
    }
}

/// A validated sweep: its grids, their ensembles and the task list.
#[derive(Debug, Clone)]
pub struct Sweep {
    file: SweepFile,
    grids: Vec<Grid>,
    tasks: Vec<Task>,
}

/// A grid as resolved from the file: name, merged base, members, axes.
pub(crate) struct GridSpec {
    pub(crate) name: Option<String>,
    pub(crate) base: Value,
    pub(crate) members: Vec<u64>,
    pub(crate) axes: Vec<Axis>,
}

fn invalid(key: impl Into<String>, reason: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        key: key.into(),
        reason: reason.into(),
    }
}

/// The members of the ensemble from `seeds` (found at `place`).
fn members(seeds: &Value, place: &str) -> Result<Vec<u64>, SweepError> {
    let bad = |r: &str| invalid(place, r.to_string());
    match seeds {
        Value::Number(n) => match n.as_u64() {
            Some(s) if (1..=1_000_000).contains(&s) => Ok((1..=s).collect()),
            _ => Err(bad("must be a count in 1..=1000000 or a list of members")),
        },
        Value::Array(list) => {
            if list.is_empty() {
                return Err(bad("the list of members is empty"));
            }
            let mut out = Vec::with_capacity(list.len());
            let mut seen = std::collections::HashSet::with_capacity(list.len());
            for v in list {
                match v.as_u64() {
                    Some(m) if m >= 1 => {
                        if !seen.insert(m) {
                            return Err(bad(&format!("member {m} is listed twice")));
                        }
                        out.push(m);
                    }
                    _ => return Err(bad(&format!("member {v} is not an integer >= 1"))),
                }
            }
            Ok(out)
        }
        _ => Err(bad("must be a count or a list of members")),
    }
}

/// The values of one axis entry (found at `place`).
fn axis_values(place: &str, v: &Value) -> Result<Vec<Value>, SweepError> {
    let place = place.to_string();
    match v {
        Value::Array(list) => {
            if list.is_empty() {
                return Err(invalid(place, "has no values"));
            }
            if let Some(bad) = list.iter().find(|v| v.is_null()) {
                return Err(invalid(place, format!("value {bad} is not a number, string or boolean (a NaN or infinity in TOML reads as null)")));
            }
            Ok(list.clone())
        }
        Value::Object(m) => {
            if let Some(k) = m
                .keys()
                .find(|k| !["from", "to", "steps"].contains(&k.as_str()))
            {
                return Err(invalid(
                    place,
                    format!("unknown range key `{k}` (expected from, to, steps)"),
                ));
            }
            let num = |k: &str| -> Result<f64, SweepError> {
                m.get(k)
                    .and_then(Value::as_f64)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| invalid(place.clone(), format!("range needs a finite `{k}`")))
            };
            let (from, to) = (num("from")?, num("to")?);
            let steps = m
                .get("steps")
                .and_then(Value::as_u64)
                .filter(|s| (1..=1_000_000).contains(s))
                .ok_or_else(|| invalid(place.clone(), "range needs `steps` in 1..=1000000"))?;
            if steps == 1 && from != to {
                return Err(invalid(place, "a range of 1 step needs from = to"));
            }
            Ok((0..steps)
                .map(|i| {
                    let x = if i + 1 == steps {
                        to
                    } else {
                        from + (to - from) * (i as f64 / (steps - 1) as f64)
                    };
                    Value::from(x)
                })
                .collect())
        }
        _ => Err(invalid(
            place,
            "must be a list of values or a range { from, to, steps }",
        )),
    }
}

/// Sets `section.key = value` in a config document.
pub(crate) fn set_key(doc: &mut Value, key: &str, value: &Value) -> Result<(), String> {
    let (section, field) = key
        .split_once('.')
        .filter(|(s, f)| !s.is_empty() && !f.is_empty() && !f.contains('.'))
        .ok_or_else(|| "an axis is a config key `section.key`".to_string())?;
    let root = doc
        .as_object_mut()
        .ok_or_else(|| "the base config is not a table".to_string())?;
    let sec = root
        .entry(section.to_string())
        .or_insert_with(|| Value::Object(Default::default()));
    sec.as_object_mut()
        .ok_or_else(|| format!("base.{section} is not a table"))?
        .insert(field.to_string(), value.clone());
    Ok(())
}

/// `base` with the sections and keys of `over` set on it.
fn merged(base: &Value, over: &Value, place: &str) -> Result<Value, SweepError> {
    let mut out = base.clone();
    let Some(over) = over.as_object() else {
        return Err(invalid(place, "must be a table of config sections"));
    };
    for (section, keys) in over {
        let Some(keys) = keys.as_object() else {
            return Err(invalid(
                format!("{place}.{section}"),
                "must be a table of config keys",
            ));
        };
        for (k, v) in keys {
            set_key(&mut out, &format!("{section}.{k}"), v)
                .map_err(|r| invalid(format!("{place}.{section}"), r))?;
        }
    }
    Ok(out)
}

/// The axes of one grid entry, checked, zipped groups as one axis.
fn resolve_axes(
    base: &Value,
    axes_in: &OrderedTable,
    zip: &[Vec<String>],
    place: &str,
) -> Result<Vec<Axis>, SweepError> {
    let key_place = |key: &str| format!("{place}axes.\"{key}\"");
    // Every single axis, checked.
    let mut single: Vec<(String, Vec<Value>)> = Vec::new();
    for (key, v) in &axes_in.0 {
        if key == "system.seed" {
            return Err(invalid(
                key_place(key),
                "the seed of each run follows from base.system.seed and the ensemble member (`seeds`); it cannot be an axis",
            ));
        }
        let mut probe = base.clone();
        set_key(&mut probe, key, &Value::Null).map_err(|r| invalid(key_place(key), r))?;
        single.push((key.clone(), axis_values(&key_place(key), v)?));
    }
    let zip_place = format!("{place}zip");
    let mut group_of: Vec<Option<usize>> = vec![None; single.len()];
    for (g, group) in zip.iter().enumerate() {
        if group.len() < 2 {
            return Err(invalid(
                &zip_place,
                format!("group {} has fewer than two axes", g + 1),
            ));
        }
        for key in group {
            let i = single
                .iter()
                .position(|(k, _)| k == key)
                .ok_or_else(|| invalid(&zip_place, format!("`{key}` is not an axis")))?;
            if group_of[i].is_some() {
                return Err(invalid(
                    &zip_place,
                    format!("`{key}` is in two groups (or twice in one)"),
                ));
            }
            group_of[i] = Some(g);
        }
        let len = |k: &String| {
            single
                .iter()
                .find(|(s, _)| s == k)
                .map_or(0, |(_, v)| v.len())
        };
        let n0 = len(&group[0]);
        if let Some(k) = group.iter().find(|k| len(k) != n0) {
            return Err(invalid(
                &zip_place,
                format!(
                    "`{}` has {} values but `{k}` has {}: zipped axes need equal lengths",
                    group[0],
                    n0,
                    len(k)
                ),
            ));
        }
    }
    let mut axes: Vec<Axis> = Vec::new();
    let mut done_groups = vec![false; zip.len()];
    for (i, (key, values)) in single.iter().enumerate() {
        match group_of[i] {
            None => axes.push(Axis {
                keys: vec![key.clone()],
                values: values.iter().map(|v| vec![v.clone()]).collect(),
            }),
            Some(g) if !done_groups[g] => {
                done_groups[g] = true;
                // In the order the axes are written, not the order of the zip list.
                let members: Vec<&(String, Vec<Value>)> = single
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| group_of[*j] == Some(g))
                    .map(|(_, a)| a)
                    .collect();
                axes.push(Axis {
                    keys: members.iter().map(|(k, _)| k.clone()).collect(),
                    values: (0..values.len())
                        .map(|p| members.iter().map(|(_, v)| v[p].clone()).collect())
                        .collect(),
                });
            }
            Some(_) => {}
        }
    }
    Ok(axes)
}

impl Sweep {
    /// Validates a sweep file and expands its task list.
    pub fn new(file: SweepFile) -> Result<Self, SweepError> {
        if !file.base.is_object() {
            return Err(invalid("base", "must be a table of config sections"));
        }
        RunFile::from_value(file.base.clone()).map_err(|source| SweepError::Config {
            place: "base".into(),
            source,
        })?;
        let first = file
            .first_member
            .as_object()
            .ok_or_else(|| invalid("first_member", "must be a table"))?;
        if let Some(s) = first.keys().find(|s| *s != "output") {
            return Err(invalid(
                format!("first_member.{s}"),
                "only `output` keys may differ between the members of an ensemble",
            ));
        }
        let mut specs = Vec::new();
        if file.grid.is_empty() {
            specs.push(GridSpec {
                name: None,
                base: file.base.clone(),
                members: members(&file.seeds, "seeds")?,
                axes: resolve_axes(&file.base, &file.axes, &file.zip, "")?,
            });
        } else {
            if !file.axes.0.is_empty() || !file.zip.is_empty() {
                return Err(invalid(
                    "axes",
                    "with [[grid]] entries, the axes (and zip) belong to each grid",
                ));
            }
            for (g, gf) in file.grid.iter().enumerate() {
                let place = format!("grid[{g}]");
                let name = &gf.name;
                if name.is_empty() || !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-')
                {
                    return Err(invalid(
                        format!("{place}.name"),
                        format!("`{name}`: a grid name is letters, digits and `-`"),
                    ));
                }
                if file.grid[..g].iter().any(|o| o.name == *name) {
                    return Err(invalid(
                        format!("{place}.name"),
                        format!("two grids are named `{name}`"),
                    ));
                }
                let base = merged(&file.base, &gf.base, &format!("{place}.base"))?;
                RunFile::from_value(base.clone()).map_err(|source| SweepError::Config {
                    place: format!("{place}.base (grid {name})"),
                    source,
                })?;
                let seeds = gf.seeds.as_ref().unwrap_or(&file.seeds);
                specs.push(GridSpec {
                    members: members(seeds, &format!("{place}.seeds"))?,
                    axes: resolve_axes(&base, &gf.axes, &gf.zip, &format!("{place}."))?,
                    name: Some(name.clone()),
                    base,
                });
            }
        }
        let points: usize = specs
            .iter()
            .map(|g| g.axes.iter().map(|a| a.values.len()).product::<usize>())
            .sum();
        let runs: usize = specs
            .iter()
            .map(|g| g.axes.iter().map(|a| a.values.len()).product::<usize>() * g.members.len())
            .sum();
        if points > 1_000_000 || runs > 10_000_000 {
            return Err(invalid("axes", "more than 10^6 points or 10^7 tasks"));
        }
        let (grids, tasks) = task::expand(&specs, &file.first_member)?;
        Ok(Self { file, grids, tasks })
    }

    /// Reads and validates a sweep document, TOML or (`json = true`) JSON.
    pub fn parse(text: &str, json: bool) -> Result<Self, SweepError> {
        let file = if json {
            SweepFile::from_json_str(text)?
        } else {
            SweepFile::from_toml_str(text)?
        };
        Self::new(file)
    }

    /// The sweep file as given.
    pub fn file(&self) -> &SweepFile {
        &self.file
    }
    /// The grids, in order (one for a sweep without `[[grid]]`).
    pub fn grids(&self) -> &[Grid] {
        &self.grids
    }
    /// Every point of every grid, grids in order.
    pub fn points(&self) -> impl Iterator<Item = (&Grid, &Point)> + '_ {
        self.grids
            .iter()
            .flat_map(|g| g.points.iter().map(move |p| (g, p)))
    }
    /// Number of points over all grids.
    pub fn point_count(&self) -> usize {
        self.grids.iter().map(|g| g.points.len()).sum()
    }
    /// The config keys of all axes of all grids, each once, in order of appearance.
    pub fn axis_keys(&self) -> Vec<&str> {
        let mut keys: Vec<&str> = Vec::new();
        for g in &self.grids {
            for k in g.axis_keys() {
                if !keys.contains(&k) {
                    keys.push(k);
                }
            }
        }
        keys
    }
    /// The keys that can differ between the sweep's points: every axis key, then every key a
    /// grid's `base` sets, each once in order of appearance (the columns a merged table gives
    /// for each point).
    pub fn varied_keys(&self) -> Vec<String> {
        let mut keys: Vec<String> = self.axis_keys().into_iter().map(String::from).collect();
        for g in &self.file.grid {
            for (section, fields) in g.base.as_object().into_iter().flatten() {
                for k in fields.as_object().into_iter().flatten().map(|(k, _)| k) {
                    let key = format!("{section}.{k}");
                    if !keys.contains(&key) {
                        keys.push(key);
                    }
                }
            }
        }
        keys
    }

    /// Every task, in id order.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(s: &str) -> Result<Sweep, SweepError> {
        Sweep::parse(s, false)
    }

    #[test]
    fn axes_keep_their_order_and_combine_as_a_product() {
        let s = sweep(
            r#"
            seeds = 2
            [axes]
            "obstacle.phi" = { from = -1.0, to = 0.0, steps = 3 }
            "contact.gamma_n" = [10, 100]
            "#,
        )
        .unwrap();
        assert_eq!(s.axis_keys(), ["obstacle.phi", "contact.gamma_n"]);
        assert_eq!(s.point_count(), 6);
        assert_eq!(s.tasks().len(), 12);
        let t = &s.tasks()[1];
        assert_eq!(t.config.engine.obstacle.phi, -1.0);
        assert_eq!(t.config.engine.contact.gamma_n, Some(100.0));
        // Range ends exact, midpoint by the formula.
        let phis: Vec<f64> = s.tasks()[..6]
            .iter()
            .step_by(2)
            .map(|t| t.config.engine.obstacle.phi)
            .collect();
        assert_eq!(phis, [-1.0, -0.5, 0.0]);
        // The second member follows all points of the first.
        assert_eq!(s.tasks()[6].member, 2);
        assert_eq!(s.tasks()[6].point, 0);
        // The same again from the canonical JSON.
        let again = Sweep::parse(&s.file().to_json(), true).unwrap();
        assert_eq!(again.file(), s.file());
        assert_eq!(again.tasks(), s.tasks());
    }

    #[test]
    fn zipped_axes_vary_together() {
        let s = sweep(
            r#"
            zip = [["system.lx", "system.ly"]]
            [base]
            system = { n = 500 }
            [axes]
            "system.lx" = [60.0, 80.0]
            "obstacle.k" = [0.8, 0.5]
            "system.ly" = [50.0, 70.0]
            "#,
        )
        .unwrap();
        assert_eq!(s.grids()[0].axes.len(), 2);
        assert_eq!(s.grids()[0].axes[0].keys, ["system.lx", "system.ly"]);
        let boxes: Vec<(f64, f64)> = s
            .tasks()
            .iter()
            .map(|t| (t.config.engine.system.lx, t.config.engine.system.ly))
            .collect();
        assert_eq!(
            boxes,
            [(60.0, 50.0), (60.0, 50.0), (80.0, 70.0), (80.0, 70.0)]
        );
    }

    #[test]
    fn grids_share_identical_runs_and_first_member_overrides_apply_once() {
        let s = sweep(
            r#"
            seeds = 2
            [base]
            system = { n = 400, lx = 40.0, ly = 40.0 }
            [first_member]
            output = { snapshot = true }
            [[grid]]
            name = "k"
            base = { obstacle = { a = 5.0 } }
            axes = { "obstacle.k" = [0.8, 0.5] }
            [[grid]]
            name = "a"
            seeds = 3
            axes = { "obstacle.a" = [4.0, 5.0] }
            "#,
        )
        .unwrap();
        let (k, a) = (&s.grids()[0], &s.grids()[1]);
        assert_eq!((k.points.len(), a.points.len()), (2, 2));
        assert_eq!(s.point_count(), 4);
        // a = 5, k = 0.8 is in both grids: its runs are the k grid's, listed in both.
        assert_eq!(a.points[1].tasks[..2], k.points[0].tasks[..]);
        // 2·2 + 2·2 − 2 shared + 2 for the third member of grid a.
        assert_eq!(s.tasks().len(), 8);
        let t = &s.tasks()[a.points[1].tasks[2]];
        assert_eq!((t.grid.as_deref(), t.member), (Some("a"), 3));
        assert_eq!(t.name, "a_a=5_member=3");
        assert_eq!(s.tasks()[0].name, "k_k=0.8_member=1");
        // Member 1 keeps a snapshot, the others do not, and their physics is the same.
        for p in s.points().map(|(_, p)| p) {
            let snaps: Vec<bool> = p
                .tasks
                .iter()
                .map(|&i| s.tasks()[i].config.output.snapshot)
                .collect();
            assert!(snaps[0] && snaps[1..].iter().all(|&x| !x), "{snaps:?}");
        }
        assert_eq!(s.axis_keys(), ["obstacle.k", "obstacle.a"]);
        let again = Sweep::parse(&s.file().to_json(), true).unwrap();
        assert_eq!(again.tasks(), s.tasks());
        for (text, key) in [
            ("[[grid]]\nname = \"x y\"\n", "grid[0].name"),
            (
                "[[grid]]\nname = \"x\"\n[[grid]]\nname = \"x\"\n",
                "grid[1].name",
            ),
            (
                "[axes]\n\"obstacle.k\" = [0.5]\n[[grid]]\nname = \"x\"\n",
                "axes",
            ),
            (
                "[first_member]\ncontact = { mu = 0.5 }\n",
                "first_member.contact",
            ),
            ("[[grid]]\nname = \"x\"\nseeds = 0\n", "grid[0].seeds"),
            (
                "[[grid]]\nname = \"x\"\naxes = { \"obstacle.k\" = [2.0] }\n",
                "grid x",
            ),
        ] {
            let e = sweep(text).expect_err(text);
            let msg = format!(
                "{e}: {:?}",
                std::error::Error::source(&e).map(|s| s.to_string())
            );
            assert!(msg.contains(key), "{text}: {msg}");
        }
    }

    #[test]
    fn bad_sweeps_name_the_key() {
        let cases = [
            ("seeds = 0", "seeds"),
            ("seeds = [1, 1]", "seeds"),
            ("seeds = [0]", "seeds"),
            ("bogus = 3", "bogus"),
            ("[axes]\n\"system.seed\" = [1, 2]", "system.seed"),
            ("[axes]\n\"obstacle.k\" = []", "obstacle.k"),
            ("[axes]\n\"obstacle.k\" = [0.5, 1.5]", "obstacle.k"),
            ("[axes]\n\"obstacle.kk\" = [0.5]", "kk"),
            ("[axes]\nphi = [0.5]", "phi"),
            ("[axes]\n\"obstacle.phi\" = { from = 0.0, to = 1.0 }", "steps"),
            ("[axes]\n\"obstacle.phi\" = { from = 0.0, to = 1.0, steps = 3, by = 2 }", "by"),
            ("[axes]\n\"obstacle.phi\" = { from = nan, to = 1.0, steps = 3 }", "from"),
            ("[axes]\n\"obstacle.k\" = [nan]", "obstacle.k"),
            ("[base]\nsystem = { n = -3 }", "system.n"),
            ("[base]\nsystem = { nn = 3 }", "nn"),
            ("zip = [[\"obstacle.a\", \"system.n\"]]\n[axes]\n\"obstacle.a\" = [5.0]", "system.n"),
            (
                "zip = [[\"obstacle.a\", \"system.n\"]]\n[axes]\n\"obstacle.a\" = [5.0]\n\"system.n\" = [100, 200]",
                "equal lengths",
            ),
        ];
        for (text, key) in cases {
            let e = sweep(text).expect_err(text);
            let msg = format!(
                "{e}: {:?}",
                std::error::Error::source(&e).map(|s| s.to_string())
            );
            assert!(msg.contains(key), "{text}: {msg}");
        }
    }
}
