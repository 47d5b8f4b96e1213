//! [`WorkBudget`]: the deadline and cancellation flag that bound the work
//! of building a map (decoding, rasterising, inflating), so that a request
//! whose map is expensive still answers within its time budget, and a
//! client that gives up stops the work.
//!
//! Long loops call [`WorkBudget::check`] every few thousand cells; a check
//! is one `Instant::now()` and one atomic load.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::MapError;

/// Cells of work between two budget checks in the map's inner loops
/// (about 0.1–1 ms of work: cheap to check, fine enough to stop on time).
pub const CHECK_EVERY_CELLS: usize = 1 << 16;

/// When to stop building a map.
#[derive(Debug, Clone, Copy, Default)]
pub struct WorkBudget<'a> {
    deadline: Option<Instant>,
    cancel: Option<&'a AtomicBool>,
}

impl<'a> WorkBudget<'a> {
    /// No deadline and no cancellation (tests, the CLI's offline tools).
    pub fn unlimited() -> Self {
        Self::default()
    }

    /// Stops at `deadline` (when given) or when `cancel` is raised.
    pub fn new(deadline: Option<Instant>, cancel: Option<&'a AtomicBool>) -> Self {
        Self { deadline, cancel }
    }

    /// The deadline, if any.
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// `Ok` while there is time left and nobody cancelled.
    ///
    /// # Errors
    /// [`MapError::Cancelled`] when the flag is raised,
    /// [`MapError::OutOfTime`] (naming `stage`) past the deadline.
    pub fn check(&self, stage: &'static str) -> Result<(), MapError> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(MapError::Cancelled);
        }
        match self.deadline {
            Some(d) if Instant::now() >= d => Err(MapError::OutOfTime { stage }),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn unlimited_never_stops() {
        assert_eq!(WorkBudget::unlimited().check("x"), Ok(()));
    }

    #[test]
    fn stops_past_the_deadline_and_on_cancel() {
        let past = Instant::now() - Duration::from_millis(1);
        assert_eq!(
            WorkBudget::new(Some(past), None).check("inflating"),
            Err(MapError::OutOfTime { stage: "inflating" })
        );
        let later = Instant::now() + Duration::from_secs(60);
        let flag = AtomicBool::new(false);
        let b = WorkBudget::new(Some(later), Some(&flag));
        assert_eq!(b.check("x"), Ok(()));
        flag.store(true, Ordering::Relaxed);
        assert_eq!(b.check("x"), Err(MapError::Cancelled));
    }
}
