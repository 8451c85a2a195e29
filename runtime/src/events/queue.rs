//! Pending occurrences of time and after events, in firing order.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// One scheduled firing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Occurrence {
    pub(crate) time: f64,
    /// Index into the model's events.
    pub(crate) event: usize,
    /// Scheduling order over the run, so equal times and events stay in order.
    pub(crate) seq: u64,
}

impl Occurrence {
    /// The firing order: time, then declaration index, then scheduling order. Times are
    /// finite (checked before scheduling), so `total_cmp` is the usual order.
    fn order(&self, other: &Self) -> Ordering {
        self.time
            .total_cmp(&other.time)
            .then(self.event.cmp(&other.event))
            .then(self.seq.cmp(&other.seq))
    }
}

/// `BinaryHeap` is a max-heap; this wrapper makes the earliest occurrence the greatest.
#[derive(Debug)]
struct Earliest(Occurrence);

impl PartialEq for Earliest {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Earliest {}

impl PartialOrd for Earliest {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Earliest {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.order(&self.0)
    }
}

/// The pending occurrences.
#[derive(Debug, Default)]
pub(crate) struct TimedQueue {
    heap: BinaryHeap<Earliest>,
    next_seq: u64,
}

impl TimedQueue {
    /// Schedule `event` at `time` (finite).
    pub(crate) fn push(&mut self, time: f64, event: usize) {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.heap.push(Earliest(Occurrence { time, event, seq }));
    }

    /// The time of the earliest occurrence.
    pub(crate) fn next_time(&self) -> Option<f64> {
        self.heap.peek().map(|earliest| earliest.0.time)
    }

    /// Move every occurrence at `time` (none can be earlier) into `due`, in firing order.
    pub(crate) fn pop_due(&mut self, time: f64, due: &mut Vec<Occurrence>) {
        due.clear();
        while self
            .heap
            .peek()
            .is_some_and(|earliest| earliest.0.time <= time)
        {
            if let Some(earliest) = self.heap.pop() {
                due.push(earliest.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occurrences_come_by_time_then_declaration_then_scheduling() {
        let mut queue = TimedQueue::default();
        queue.push(2.0, 3);
        queue.push(1.0, 5);
        queue.push(2.0, 1);
        queue.push(2.0, 3);
        queue.push(1.0, 2);
        let mut due = Vec::new();
        queue.pop_due(1.0, &mut due);
        let events: Vec<usize> = due.iter().map(|o| o.event).collect();
        assert_eq!(events, [2, 5]);
        assert_eq!(queue.next_time(), Some(2.0));
        queue.pop_due(2.0, &mut due);
        let order: Vec<(usize, u64)> = due.iter().map(|o| (o.event, o.seq)).collect();
        assert_eq!(order, [(1, 2), (3, 0), (3, 3)]);
        assert_eq!(queue.next_time(), None);
    }
}
