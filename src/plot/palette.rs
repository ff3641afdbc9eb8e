//! The one colour scheme of the figures and the replay page: the Okabe–Ito palette (Okabe & Ito
//! 2008, colour-blind safe), one colour per role. Roles are also told apart by shape (robot a
//! triangle, humans circles, locations squares, alternatives hollow diamonds), so a greyscale
//! print and a reader who cannot tell two colours apart still see who is who.
//!
//! The figures read the colours through [`Role::rgb`]; the replay page gets the same values as
//! CSS custom properties from [`css_variables`], so the two cannot drift apart.

/// A drawn role and its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// The robot that carries the layer: blue.
    Robot,
    /// Human `i` in scenario order: vermillion, reddish purple, bluish green, then greys (never
    /// black, the colour of the ink marks: the order's frame, the harm cross, the rules).
    Human(usize),
    /// A dangerous location: orange, always with a hatched or shaded square.
    Dangerous,
    /// A safe location: sky blue (only ever a shaded zone and a square, never a path, so it is
    /// not read as the robot's darker blue; bluish green goes to the third human's path).
    Safe,
    /// A behavioural alternative: yellow, outlined in black.
    Alternative,
    /// Δq, rates, the enforced arrow: black.
    Ink,
    /// Predicted paths, thresholds, intervals.
    Grey,
    /// The law a layer cycle rests on (MODEL.md §5.6), 1 to 3, or 0 for none: greys from dark
    /// (Law 1) to light (none), so that no law shares a colour with a role; a strip of laws
    /// also names each law in words.
    Law(u8),
    /// Series `i` of a rate figure (sweeps, q(d)): black, sky blue, grey, then again; series
    /// also differ by marker shape and size.
    Series(usize),
}

const ROBOT: [u8; 3] = [0x00, 0x72, 0xB2];
const HUMANS: [[u8; 3]; 3] = [[0xD5, 0x5E, 0x00], [0xCC, 0x79, 0xA7], [0x00, 0x9E, 0x73]];
const MORE_HUMANS: [[u8; 3]; 2] = [[0x6E, 0x6E, 0x6E], [0xA0, 0xA0, 0xA0]];
const DANGEROUS: [u8; 3] = [0xE6, 0x9F, 0x00];
const SAFE: [u8; 3] = [0x56, 0xB4, 0xE9];
const ALTERNATIVE: [u8; 3] = [0xF0, 0xE4, 0x42];
const INK: [u8; 3] = [0x00, 0x00, 0x00];
const GREY: [u8; 3] = [0x6E, 0x6E, 0x6E];
const SERIES: [[u8; 3]; 3] = [[0x00, 0x00, 0x00], [0x56, 0xB4, 0xE9], [0x8C, 0x8C, 0x8C]];
/// No law, Law 1, Law 2, Law 3.
const LAWS: [[u8; 3]; 4] = [
    [0xEE, 0xEE, 0xEE],
    [0x30, 0x30, 0x30],
    [0x80, 0x80, 0x80],
    [0xC0, 0xC0, 0xC0],
];

impl Role {
    /// The role's colour as red, green, blue.
    pub(crate) fn rgb(self) -> [u8; 3] {
        match self {
            Role::Robot => ROBOT,
            Role::Human(i) if i < HUMANS.len() => HUMANS[i],
            Role::Human(i) => MORE_HUMANS[(i - HUMANS.len()) % MORE_HUMANS.len()],
            Role::Dangerous => DANGEROUS,
            Role::Safe => SAFE,
            Role::Alternative => ALTERNATIVE,
            Role::Ink => INK,
            Role::Grey => GREY,
            Role::Law(n) => LAWS[usize::from(n.min(3))],
            Role::Series(i) => SERIES[i % SERIES.len()],
        }
    }

    /// The role's colour as `#RRGGBB`.
    pub(crate) fn hex(self) -> String {
        let [r, g, b] = self.rgb();
        format!("#{r:02X}{g:02X}{b:02X}")
    }
}

/// The scheme as CSS custom properties (`--robot`, `--human-0` … `--human-{n-1}`,
/// `--dangerous`, `--safe`, `--alternative`, `--ink`, `--grey`, `--law0` (none) … `--law3`), for a
/// page with `humans` humans.
pub(crate) fn css_variables(humans: usize) -> String {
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
    for n in 0..=3 {
        push(&format!("law{n}"), Role::Law(n));
    }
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
        // No human is drawn in the ink of the marks (order frame, harm cross, rules), nor in
        // a grey of the laws' strip.
        for h in 0..5 {
            let c = Role::Human(h).rgb();
            assert_ne!(c, Role::Ink.rgb(), "human {h} is drawn in ink");
            assert!(
                (0..=3).all(|n| Role::Law(n).rgb() != c),
                "human {h} is a law's grey"
            );
        }
        assert!(css_variables(2).contains("--human-1: #CC79A7;"));
        // The laws' greys differ from each other and from every role's colour.
        let laws: Vec<[u8; 3]> = (0..=3).map(|n| Role::Law(n).rgb()).collect();
        for (i, l) in laws.iter().enumerate() {
            assert!(laws[i + 1..].iter().all(|m| m != l));
            assert!(
                roles.iter().all(|r| r.rgb() != *l),
                "law {i} shares a colour"
            );
        }
        assert!(css_variables(1).contains("--law1: #303030;"));
    }
}
