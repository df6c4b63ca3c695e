//! A name -> handle index over lists that hold the names themselves, so that the index
//! stores no second copy of each name. Skeletons and the language's checker build one per
//! skeleton; copying every joint name into a `HashMap<String, _>` was a tenth of the
//! allocations of checking and evaluating a script (callgrind, `benches/lang.rs`).

use std::hash::BuildHasher as _;

use hashbrown::HashTable;

/// Handles (positions, ids) keyed by the names their owner stores; the first handle of a
/// name wins. Every call passes `name_of`, which reads the name of a handle.
#[derive(Clone)]
pub struct NameIndex<V = usize> {
    table: HashTable<V>,
    state: foldhash::fast::RandomState,
}

impl<V> Default for NameIndex<V> {
    fn default() -> Self {
        Self {
            table: HashTable::new(),
            state: foldhash::fast::RandomState::default(),
        }
    }
}

/// The index is a function of the names it indexes, which its owner compares itself.
impl<V> PartialEq for NameIndex<V> {
    fn eq(&self, other: &Self) -> bool {
        self.table.len() == other.table.len()
    }
}

impl<V> std::fmt::Debug for NameIndex<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "NameIndex({} names)", self.table.len())
    }
}

impl NameIndex<usize> {
    /// Indexes every name of `names` (`name_of` reads one) by position; a repeated name
    /// keeps its first position.
    #[must_use]
    pub fn build<'a, T: 'a>(names: &'a [T], name_of: impl Fn(&'a T) -> &'a str) -> Self {
        let mut index = Self::with_capacity(names.len());
        for i in 0..names.len() {
            index.insert(i, |k| names.get(k).map_or("", &name_of));
        }
        index
    }
}

impl<V: Copy> NameIndex<V> {
    /// An empty index with room for `n` names.
    #[must_use]
    pub fn with_capacity(n: usize) -> Self {
        Self {
            table: HashTable::with_capacity(n),
            state: foldhash::fast::RandomState::default(),
        }
    }

    /// Adds handle `i`, whose name `name_of(i)` gives, unless its name is indexed
    /// already: then returns the handle indexed first.
    pub fn insert<'a>(&mut self, i: V, name_of: impl Fn(V) -> &'a str) -> Option<V> {
        let name = name_of(i);
        let state = &self.state;
        let hash = state.hash_one(name);
        match self.table.entry(
            hash,
            |&k| name_of(k) == name,
            |&k| state.hash_one(name_of(k)),
        ) {
            hashbrown::hash_table::Entry::Occupied(e) => Some(*e.get()),
            hashbrown::hash_table::Entry::Vacant(e) => {
                e.insert(i);
                None
            }
        }
    }

    /// The first handle of `name`.
    #[must_use]
    pub fn find<'a>(&self, name: &str, name_of: impl Fn(V) -> &'a str) -> Option<V> {
        let hash = self.state.hash_one(name);
        self.table.find(hash, |&k| name_of(k) == name).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_position_wins() {
        let names = ["a", "b", "a", "c"];
        let index = NameIndex::build(&names, |s| s);
        let at = |k: usize| names.get(k).copied().unwrap_or("");
        assert_eq!(index.find("a", at), Some(0));
        assert_eq!(index.find("c", at), Some(3));
        assert_eq!(index.find("z", at), None);
        let many: Vec<String> = (0..10_000).map(|i| format!("j{i}")).collect();
        let index = NameIndex::build(&many, String::as_str);
        let at = |k: usize| many.get(k).map_or("", String::as_str);
        assert!((0..10_000).all(|i| index.find(&many[i], at) == Some(i)));
    }
}
