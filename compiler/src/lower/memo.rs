//! Lowering on demand: each declaration is lowered the first time something uses it, and the
//! result is kept. A declaration met again while it is being lowered depends on itself; that
//! is reported as a cycle (once) and the inner use gets no value.

use std::collections::HashMap;
use std::hash::Hash;

use super::Lowerer;
use crate::diag::Diagnostic;

/// The results of one kind of declaration, by key.
#[derive(Debug)]
pub(super) struct Memo<K, T> {
    slots: HashMap<K, Slot<T>>,
}

#[derive(Clone, Copy, Debug)]
enum Slot<T> {
    InProgress,
    Done(Option<T>),
}

/// What [`Memo::enter`] found.
pub(super) enum Entry<T> {
    /// Lowered before: its result (`None` when it failed).
    Done(Option<T>),
    /// Being lowered now: a use of it from inside its own definition.
    Cycle,
    /// Not lowered yet; now marked in progress. Finish with [`Memo::finish`] or
    /// [`Memo::forget`].
    New,
}

impl<K, T> Default for Memo<K, T> {
    fn default() -> Memo<K, T> {
        Memo {
            slots: HashMap::new(),
        }
    }
}

impl<K: Hash + Eq, T: Clone> Memo<K, T> {
    /// Look `key` up, marking it in progress when it is new.
    pub(super) fn enter(&mut self, key: K) -> Entry<T> {
        match self.slots.get(&key) {
            Some(Slot::Done(value)) => Entry::Done(value.clone()),
            Some(Slot::InProgress) => Entry::Cycle,
            None => {
                self.slots.insert(key, Slot::InProgress);
                Entry::New
            }
        }
    }

    /// Keep `value` as `key`'s result.
    pub(super) fn finish(&mut self, key: K, value: Option<T>) {
        self.slots.insert(key, Slot::Done(value));
    }

    /// The result kept for `key`, if it was lowered and did not fail.
    pub(super) fn get(&self, key: &K) -> Option<&T> {
        match self.slots.get(key) {
            Some(Slot::Done(Some(value))) => Some(value),
            _ => None,
        }
    }

    /// Drop `key`, so that its next use lowers it again (for results that depend on the use).
    pub(super) fn forget(&mut self, key: &K) {
        self.slots.remove(key);
    }
}

impl<'a> Lowerer<'a> {
    /// `key`'s result in the memo that `memo` picks out of the lowerer, computed by `compute`
    /// on first use. A use during its own computation reports `cycle`'s diagnostic (once, even
    /// inside a probe) and gets `None`.
    pub(super) fn memoized<K: Hash + Eq + Clone, T: Clone>(
        &mut self,
        memo: fn(&mut Self) -> &mut Memo<K, T>,
        key: K,
        cycle: impl FnOnce(&mut Self) -> Diagnostic,
        compute: impl FnOnce(&mut Self) -> Option<T>,
    ) -> Option<T> {
        match memo(self).enter(key.clone()) {
            Entry::Done(value) => value,
            Entry::Cycle => {
                let diagnostic = cycle(self);
                self.cycle_error(diagnostic);
                None
            }
            Entry::New => {
                let value = compute(self);
                memo(self).finish(key, value.clone());
                value
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Entry, Memo};

    #[test]
    fn a_key_is_new_then_in_progress_then_done() {
        let mut memo: Memo<u32, f64> = Memo::default();
        assert!(matches!(memo.enter(1), Entry::New));
        assert!(matches!(memo.enter(1), Entry::Cycle));
        memo.finish(1, Some(2.5));
        assert!(matches!(memo.enter(1), Entry::Done(Some(v)) if v == 2.5));
        assert!(matches!(memo.enter(2), Entry::New));
        memo.forget(&2);
        assert!(matches!(memo.enter(2), Entry::New));
        memo.finish(2, None);
        assert!(matches!(memo.enter(2), Entry::Done(None)));
    }
}
