//! The one colour scheme of the figures and the replay page: the Okabe–Ito palette (Okabe & Ito
//! 2008, colour-blind safe), one colour per role, its vermillion darkened for H1 so that the
//! human beside a dangerous location stands apart from that location's orange. Roles are also told apart by shape (robot a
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
    /// Human `i` in scenario order: dark vermillion, reddish purple, bluish green, then greys (never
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
/// H1 is Okabe–Ito's vermillion (#D55E00) darkened to #A03C00: the first human is the one most
/// often drawn beside a dangerous location, and the plain vermillion was too near its orange
/// (CIEDE2000 22.2 to the orange in normal vision, 12.5 with deuteranopia, 18.2 protanopia, 15.5
/// tritanopia; Machado et al. 2009 simulation); darker, it stands apart from the orange by
/// lightness, which no colour-vision deficiency takes away (35.6, 28.5, 34.6, 30.2), and from
/// every other role by at least 21.9 in each (issue 19).
const HUMANS: [[u8; 3]; 3] = [[0xA0, 0x3C, 0x00], [0xCC, 0x79, 0xA7], [0x00, 0x9E, 0x73]];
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

    /// Relative luminance (WCAG 2), from sRGB.
    fn luminance(c: [u8; 3]) -> f64 {
        let lin = |v: u8| {
            let v = f64::from(v) / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
    }

    /// H1, the human most often drawn beside a dangerous location, stands apart from its
    /// orange by lightness, which a colour-vision deficiency keeps (issue 19: vermillion
    /// #D55E00 beside orange #E69F00, a contrast of 1.7).
    #[test]
    fn the_first_human_stands_apart_from_the_dangerous_orange_by_lightness() {
        let contrast = |a: [u8; 3], b: [u8; 3]| {
            let (la, lb) = (luminance(a), luminance(b));
            (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
        };
        let h1 = Role::Human(0).rgb();
        assert!(contrast(h1, Role::Dangerous.rgb()) >= 2.5);
        assert!(contrast([0xD5, 0x5E, 0x00], Role::Dangerous.rgb()) < 2.0);
        // Still a colour, not a grey the strip or the paths use.
        assert!(h1[0] > 2 * h1[1] && h1[1] > h1[2]);
    }
}
