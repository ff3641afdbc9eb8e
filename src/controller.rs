//! The robot controller (the paper's figure 1, the green part; MODEL.md §4).
//!
//! It holds the robot's own goal: the scenario's, replaced at t = 0 by a human's spoken command.
//! Each layer cycle either enforces an alternative, which becomes the robot's target, or not, and
//! then the target reverts to the goal (or, with none, the robot holds where it stands). This is
//! how the robot "then proceeds to carry out the order" once the human is safe.

use crate::layer::{AlternativeKind, Decision};
use crate::world::Target;

/// The robot's own controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Controller {
    goal: Option<usize>,
    command: Option<usize>,
}

impl Controller {
    /// A controller with the scenario's goal and the command spoken at t = 0, if any.
    pub fn new(goal: Option<usize>, command: Option<usize>) -> Controller {
        Controller {
            goal: command.or(goal),
            command,
        }
    }

    /// The goal the controller pursues (the command, if one was given).
    pub fn goal(&self) -> Option<usize> {
        self.goal
    }

    /// The command the robot received, if any.
    pub fn command(&self) -> Option<usize> {
        self.command
    }

    /// The target after a layer cycle: the enforced alternative, or the controller's own goal.
    pub fn target(&self, decision: &Decision) -> Target {
        match decision.enforced_alternative() {
            Some(a) => match a.candidate.kind {
                AlternativeKind::Location(l) => Target::Location(l),
                AlternativeKind::PathPoint { .. } => Target::Point(a.candidate.target),
                AlternativeKind::Hold => Target::Hold,
            },
            None => self.goal.map_or(Target::Hold, Target::Location),
        }
    }
}
