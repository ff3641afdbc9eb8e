//! Sweep grids: the full factorial of `KEY=VALUES` axes, and its size limit. The axes' syntax and
//! setting one cell's values in a scenario file's TOML (so a swept value passes every check a
//! value in the file would) are the scenario's ([`crate::scenario::keys`]).

use toml::Value;

use crate::scenario::keys::Axis;

use crate::error::{Error, Result};
use crate::scenario::limits::MAX_SWEEP_CELLS;

/// The number of cells of `axes` times `bases` scenarios, checked against
/// [`MAX_SWEEP_CELLS`] before any cell is built (a product of a few long ranges overflows memory
/// long before it would finish).
pub(crate) fn check_size(axes: &[Axis], bases: usize) -> Result<u64> {
    let mut n = bases.max(1) as u64;
    for a in axes {
        n = n.saturating_mul(a.values.len() as u64);
    }
    if n > MAX_SWEEP_CELLS {
        let sizes: Vec<String> = axes
            .iter()
            .map(|a| format!("{} ({} values)", a.key, a.values.len()))
            .collect();
        return Err(Error::Limit {
            message: format!(
                "the sweep has {n} cells ({} scenario(s) × {}); at most {MAX_SWEEP_CELLS}",
                bases.max(1),
                sizes.join(" × ")
            ),
            asked: n,
            limit: MAX_SWEEP_CELLS,
        });
    }
    Ok(n)
}

/// The full factorial grid of `axes`, in row-major order (the last axis varies fastest); fails
/// beyond [`MAX_SWEEP_CELLS`] cells.
pub(crate) fn cells(axes: &[Axis]) -> Result<Vec<Vec<Value>>> {
    check_size(axes, 1)?;
    Ok(axes.iter().fold(vec![Vec::new()], |acc, axis| {
        acc.iter()
            .flat_map(|prefix| {
                axis.values.iter().map(move |v| {
                    let mut c = prefix.clone();
                    c.push(v.clone());
                    c
                })
            })
            .collect()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_the_full_factorial_with_the_last_axis_fastest() {
        let a = Axis::parse("a=1,2").unwrap();
        let b = Axis::parse("b=10,20,30").unwrap();
        let g = cells(&[a, b]).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], vec![Value::Integer(1), Value::Integer(10)]);
        assert_eq!(g[1], vec![Value::Integer(1), Value::Integer(20)]);
        assert_eq!(g[5], vec![Value::Integer(2), Value::Integer(30)]);
        assert_eq!(cells(&[]).unwrap(), vec![Vec::<Value>::new()]);
    }

    #[test]
    fn a_grid_beyond_the_cell_limit_is_a_limit_error() {
        let huge = Axis::parse("layer.beta=1:1000:1").unwrap();
        match check_size(&[huge.clone(), huge.clone(), huge], 1) {
            Err(crate::Error::Limit { asked, limit, .. }) => {
                assert_eq!((asked, limit), (1_000_000_000, MAX_SWEEP_CELLS));
            }
            other => panic!("expected Limit, got {other:?}"),
        }
    }

    #[test]
    fn a_grid_beyond_the_cell_limit_is_refused_before_it_is_built() {
        let a = Axis::parse("a=0:999:1").unwrap();
        let b = Axis::parse("b=0:999:1").unwrap();
        let e = cells(&[a.clone(), b]).unwrap_err().to_string();
        assert!(
            e.contains("1000000 cells") && e.contains("at most 100000"),
            "{e}"
        );
        assert_eq!(check_size(&[a], 3).unwrap(), 3000);
    }
}
