//! Small geometric helpers shared by the world and the layer.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (-π, π].
#[inline]
pub(crate) fn wrap_angle(a: f64) -> f64 {
    let x = a + PI;
    // fmod returns x itself on [0, TAU), so skipping it there gives the same bits, faster.
    let w = if (0.0..TAU).contains(&x) {
        x - PI
    } else {
        x.rem_euclid(TAU) - PI
    };
    if w <= -PI { w + TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-12);
        assert!((wrap_angle(-0.5 - TAU) + 0.5).abs() < 1e-12);
    }

    proptest::proptest! {
        /// The fast path gives the same bits as always calling `rem_euclid`.
        #[test]
        fn the_fast_path_changes_no_bit(a in -20.0..20.0f64) {
            let w = (a + PI).rem_euclid(TAU) - PI;
            let slow = if w <= -PI { w + TAU } else { w };
            proptest::prop_assert_eq!(wrap_angle(a).to_bits(), slow.to_bits());
        }
    }
}
