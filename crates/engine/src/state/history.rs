//! Per-contact state of the history contact law (`contact.law = "hooke_history"`): the elastic
//! tangential displacement ξ of each contact that touched at the last step
//! (granlift-contact's `history` module has the law; docs/model.md, "Tangential history").
//!
//! A contact is named by what touches, not by where it is stored: the grain identities
//! ([`crate::Simulation::ids`]) of a pair, or a grain's identity and the fixed body (obstacle,
//! lower or upper wall). So the state follows its contact through neighbour-list rebuilds,
//! the slab sorting that permutes storage (`run.reorder`), a pair listed in the other order
//! after a rebuild (ξ is stored for the lower identity and negated for the other order) and
//! reinsertion (a reinserted grain's old contacts are not evaluated again, so they end).
//!
//! Each step reads the table of the last step and writes a new one holding exactly the
//! contacts that touched in this step's force evaluation: a contact that came apart is
//! forgotten and one that forms starts from ξ = 0, as in LAMMPS. The new table is a function
//! of the set of writes, not of their order, so the threads and slabs may produce them in any
//! order (each contact is written once: by the slab that owns its first grain). The table is
//! sorted by key, so it serialises deterministically and is looked up by binary search (a few
//! hundred contacts: cheaper than hashing, and no hasher state to save).

/// The key of a contact: the lower identity in the high 32 bits, the other (a grain identity,
/// or one of the fixed-body codes) in the low 32 bits.
pub(crate) type Key = u64;

/// Fixed-body codes in the low half of a key (above every grain identity).
pub(crate) const OBSTACLE: u32 = u32::MAX;
pub(crate) const WALL_LOW: u32 = u32::MAX - 1;
pub(crate) const WALL_HIGH: u32 = u32::MAX - 2;

/// The key of the pair of grains with identities `a` and `b`, and the sign that turns the
/// stored displacement (of the lower identity relative to the higher) into that of `a`
/// relative to `b`.
#[inline]
pub(crate) fn pair_key(a: u32, b: u32) -> (Key, f64) {
    if a < b {
        ((a as u64) << 32 | b as u64, 1.0)
    } else {
        ((b as u64) << 32 | a as u64, -1.0)
    }
}

/// The key of grain `a`'s contact with a fixed body.
#[inline]
pub(crate) fn body_key(a: u32, body: u32) -> Key {
    (a as u64) << 32 | body as u64
}

/// One contact's state: its key and ξ.
pub(crate) type Entry = (Key, [f64; 2]);

/// The contacts of the last step and their displacements.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct ContactHistory {
    /// Sorted by key, keys unique.
    entries: Vec<Entry>,
}

impl ContactHistory {
    /// ξ of the contact `key` at the last step; zero for a contact that did not touch then.
    #[inline]
    pub(crate) fn get(&self, key: Key) -> [f64; 2] {
        match self.entries.binary_search_by_key(&key, |e| e.0) {
            Ok(k) => self.entries[k].1,
            Err(_) => [0.0; 2],
        }
    }

    /// Replaces the table by this step's contacts (`writes`, in any order, each key once),
    /// leaving the old entries' storage in `writes` for the next step.
    pub(crate) fn replace(&mut self, writes: &mut Vec<Entry>) {
        writes.sort_unstable_by_key(|e| e.0);
        std::mem::swap(&mut self.entries, writes);
        writes.clear();
    }

    /// The contacts held, sorted by key (what a checkpoint keeps).
    pub(crate) fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// A table of `entries` in any order (a restored checkpoint; [`ContactHistory::check`]
    /// then checks them).
    pub(crate) fn from_entries(mut entries: Vec<Entry>) -> Self {
        entries.sort_unstable_by_key(|e| e.0);
        Self { entries }
    }

    /// The number of contacts held.
    pub(crate) fn len(&self) -> usize {
        self.entries.len()
    }

    /// Checks a restored table: keys sorted and unique, grain identities below `n`,
    /// displacements finite.
    pub(crate) fn check(&self, n: usize) -> Result<(), String> {
        let grain = |id: u32| (id as usize) < n;
        let body = |id: u32| grain(id) || id >= WALL_HIGH;
        for (k, &(key, xi)) in self.entries.iter().enumerate() {
            let (a, b) = ((key >> 32) as u32, key as u32);
            if !(grain(a) && body(b) && (b >= WALL_HIGH || a < b)) {
                return Err(format!("contact history names grains {a} and {b}"));
            }
            if k > 0 && self.entries[k - 1].0 >= key {
                return Err("contact history is not sorted".into());
            }
            if !(xi[0].is_finite() && xi[1].is_finite()) {
                return Err("contact history holds a non-finite displacement".into());
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pair key does not depend on the order, and the sign turns ξ round with it.
    #[test]
    fn pair_key_is_symmetric_with_a_sign() {
        assert_eq!(pair_key(3, 7).0, pair_key(7, 3).0);
        assert_eq!((pair_key(3, 7).1, pair_key(7, 3).1), (1.0, -1.0));
        assert_ne!(pair_key(3, 7).0, body_key(3, OBSTACLE));
    }

    /// A table holds exactly the last step's writes, whatever their order.
    #[test]
    fn replace_keeps_only_this_steps_contacts() {
        let mut h = ContactHistory::default();
        let mut w = vec![
            (pair_key(2, 1).0, [1.0, 2.0]),
            (body_key(0, OBSTACLE), [3.0, 4.0]),
        ];
        h.replace(&mut w);
        assert_eq!(h.get(pair_key(1, 2).0), [1.0, 2.0]);
        assert_eq!(h.get(body_key(0, OBSTACLE)), [3.0, 4.0]);
        assert!(h.check(3).is_ok());
        assert!(h.check(2).is_err());
        w.push((body_key(0, OBSTACLE), [5.0, 6.0]));
        h.replace(&mut w);
        assert_eq!(h.get(pair_key(1, 2).0), [0.0; 2]);
        assert_eq!((h.get(body_key(0, OBSTACLE)), h.len()), ([5.0, 6.0], 1));
    }
}
