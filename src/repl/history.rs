//! Undo and redo: a bounded stack of snapshots, each labelled with the command that made the
//! change it undoes.

/// Snapshots before (`past`) and after (`future`) the current state.
#[derive(Debug, Clone)]
pub struct UndoStack<T> {
    past: Vec<(String, T)>,
    future: Vec<(String, T)>,
    limit: usize,
}

impl<T> UndoStack<T> {
    /// An empty stack keeping at most `limit` undo steps (at least 1).
    #[must_use]
    pub fn new(limit: usize) -> Self {
        Self {
            past: Vec::new(),
            future: Vec::new(),
            limit: limit.max(1),
        }
    }

    /// Records `before`, the state before the change `label`; clears the redo list.
    pub fn record(&mut self, label: impl Into<String>, before: T) {
        if self.past.len() == self.limit {
            self.past.remove(0);
        }
        self.past.push((label.into(), before));
        self.future.clear();
    }

    /// Undoes one change: swaps `current` with the last recorded state and returns the label of
    /// the undone change, or `None` when there is nothing to undo.
    pub fn undo(&mut self, current: &mut T) -> Option<String> {
        let (label, mut state) = self.past.pop()?;
        std::mem::swap(current, &mut state);
        self.future.push((label.clone(), state));
        Some(label)
    }

    /// Redoes the last undone change; returns its label, or `None`.
    pub fn redo(&mut self, current: &mut T) -> Option<String> {
        let (label, mut state) = self.future.pop()?;
        std::mem::swap(current, &mut state);
        self.past.push((label.clone(), state));
        Some(label)
    }

    /// How many steps can be undone and redone.
    #[must_use]
    pub fn depth(&self) -> (usize, usize) {
        (self.past.len(), self.future.len())
    }

    /// Forgets every step (after `:load`).
    pub fn clear(&mut self) {
        self.past.clear();
        self.future.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_and_branching() {
        let mut h = UndoStack::new(10);
        let mut s = 0;
        h.record("a", s);
        s = 1;
        h.record("b", s);
        s = 2;
        assert_eq!(h.undo(&mut s).as_deref(), Some("b"));
        assert_eq!(s, 1);
        assert_eq!(h.undo(&mut s).as_deref(), Some("a"));
        assert_eq!(s, 0);
        assert_eq!(h.undo(&mut s), None);
        assert_eq!(h.redo(&mut s).as_deref(), Some("a"));
        assert_eq!(s, 1);
        h.record("c", s);
        s = 3;
        assert_eq!(h.redo(&mut s), None, "a new change drops the redo list");
        assert_eq!(h.depth(), (2, 0));
        assert_eq!(h.undo(&mut s).as_deref(), Some("c"));
        assert_eq!(s, 1);
    }

    #[test]
    fn bounded() {
        let mut h = UndoStack::new(2);
        let mut s = 0;
        for i in 1..=5 {
            h.record(format!("{i}"), s);
            s = i;
        }
        assert_eq!(h.depth(), (2, 0));
        h.undo(&mut s);
        h.undo(&mut s);
        assert_eq!(s, 3);
    }
}
