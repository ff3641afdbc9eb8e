//! The laws a decision can rest on: Asimov's three (the paper's rule set, MODEL.md §5.5) and
//! "none". Every rule set names one of them for each decision, and the outputs count them.

use serde::Serialize;

/// Which of Asimov's laws a decision rests on (for the interpretation module).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Law {
    /// Law 1: a robot may not allow a human being to come to harm.
    First,
    /// Law 2: a robot must obey orders, unless that conflicts with Law 1.
    Second,
    /// Law 3: a robot must protect itself, unless that conflicts with Law 1 or 2.
    Third,
    /// None: no law objects to what the robot is doing.
    None,
}

impl Law {
    /// Every law: Law 1, 2, 3, then none (the order of a trial's per-law cycle counts).
    pub const ALL: [Law; 4] = [Law::First, Law::Second, Law::Third, Law::None];

    /// Short name for output files ("law1").
    pub fn name(self) -> &'static str {
        match self {
            Law::First => "law1",
            Law::Second => "law2",
            Law::Third => "law3",
            Law::None => "none",
        }
    }
}
