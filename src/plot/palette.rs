//! The one colour scheme of the figures and the replay page: the Okabe–Ito palette (Okabe & Ito
//! 2008, colour-blind safe), one colour per role. Roles are also told apart by shape (robot a
//! triangle, humans circles, locations squares, alternatives hollow diamonds), so a greyscale
//! print and a reader who cannot tell two colours apart still see who is who.
//!
//! The figures read the colours through [`Role::rgb`]; the replay page gets the same values as
//! CSS custom properties from [`css_variables`], so the two cannot drift apart.

/// A drawn role and its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The robot that carries the layer: blue.
    Robot,
    /// Human `i` in scenario order: vermillion, reddish purple, black, then greys.
    Human(usize),
    /// A dangerous location: orange, always with a hatched or shaded square.
    Dangerous,
    /// A safe location: bluish green.
    Safe,
    /// A behavioural alternative: yellow, outlined in black.
    Alternative,
    /// Δq, rates, the enforced arrow: black.
    Ink,
    /// Predicted paths, thresholds, intervals.
    Grey,
}

const ROBOT: [u8; 3] = [0x00, 0x72, 0xB2];
const HUMANS: [[u8; 3]; 3] = [[0xD5, 0x5E, 0x00], [0xCC, 0x79, 0xA7], [0x00, 0x00, 0x00]];
const MORE_HUMANS: [[u8; 3]; 2] = [[0x6E, 0x6E, 0x6E], [0xA0, 0xA0, 0xA0]];
const DANGEROUS: [u8; 3] = [0xE6, 0x9F, 0x00];
const SAFE: [u8; 3] = [0x00, 0x9E, 0x73];
const ALTERNATIVE: [u8; 3] = [0xF0, 0xE4, 0x42];
const INK: [u8; 3] = [0x00, 0x00, 0x00];
const GREY: [u8; 3] = [0x6E, 0x6E, 0x6E];

impl Role {
    /// The role's colour as red, green, blue.
    pub fn rgb(self) -> [u8; 3] {
        match self {
            Role::Robot => ROBOT,
            Role::Human(i) if i < HUMANS.len() => HUMANS[i],
            Role::Human(i) => MORE_HUMANS[(i - HUMANS.len()) % MORE_HUMANS.len()],
            Role::Dangerous => DANGEROUS,
            Role::Safe => SAFE,
            Role::Alternative => ALTERNATIVE,
            Role::Ink => INK,
            Role::Grey => GREY,
        }
    }

    /// The role's colour as `#RRGGBB`.
    pub fn hex(self) -> String {
        let [r, g, b] = self.rgb();
        format!("#{r:02X}{g:02X}{b:02X}")
    }
}

/// The scheme as CSS custom properties (`--robot`, `--human-0` … `--human-{n-1}`,
/// `--dangerous`, `--safe`, `--alternative`, `--ink`, `--grey`), for a page with `humans` humans.
pub fn css_variables(humans: usize) -> String {
    let mut s = String::from(":root {");
    let mut push = |name: &str, role: Role| s.push_str(&format!(" --{name}: {};", role.hex()));
    push("robot", Role::Robot);
    for i in 0..humans {
        push(&format!("human-{i}"), Role::Human(i));
    }
    push("dangerous", Role::Dangerous);
    push("safe", Role::Safe);
    push("alternative", Role::Alternative);
    push("ink", Role::Ink);
    push("grey", Role::Grey);
    s.push_str(" }");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_role_of_a_three_human_figure_has_its_own_colour() {
        let roles = [
            Role::Robot,
            Role::Human(0),
            Role::Human(1),
            Role::Human(2),
            Role::Dangerous,
            Role::Safe,
            Role::Alternative,
        ];
        for (i, a) in roles.iter().enumerate() {
            for b in &roles[i + 1..] {
                assert_ne!(a.rgb(), b.rgb(), "{a:?} and {b:?} share a colour");
            }
        }
        assert!(css_variables(2).contains("--human-1: #CC79A7;"));
    }
}
