//! One dispatch over the dimension.
//!
//! A map is 2D or 3D by what the request sends, so the dimension is known
//! only at run time, while everything under it (grids, planners, sessions,
//! scenes) is generic over `const D: usize`. Every value of "either
//! dimension" is a [`ByDim`] — `AnyGrid`, `AnySession`, the benchmark's
//! scenes — and the two macros write its pair of arms when both run the same
//! generic code:
//!
//! ```
//! use rrtformer::map::{AnyGrid, ByDim, Grid};
//! use rrtformer::{map_dim, on_dim};
//!
//! let grid: AnyGrid = ByDim::D2(Grid::<2>::empty([4, 3], 0.5, [0.0; 2]).unwrap());
//! assert_eq!(on_dim!(&grid, g => g.cell_count()), 12);
//! let sizes = map_dim!(&grid, g => g.size());
//! assert_eq!(sizes, ByDim::D2([4, 3]));
//! assert_eq!(grid.dimension(), 2);
//! ```

/// A value of a 2D type or of its 3D counterpart (`Grid<2>` or `Grid<3>`,
/// `Session<2>` or `Session<3>`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByDim<T2, T3> {
    /// Two dimensions.
    D2(T2),
    /// Three dimensions.
    D3(T3),
}

impl<T2, T3> ByDim<T2, T3> {
    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        match self {
            ByDim::D2(_) => 2,
            ByDim::D3(_) => 3,
        }
    }

    /// The value borrowed, in the same dimension.
    pub fn as_ref(&self) -> ByDim<&T2, &T3> {
        match self {
            ByDim::D2(v) => ByDim::D2(v),
            ByDim::D3(v) => ByDim::D3(v),
        }
    }
}

/// Runs the same (generic) code on a [`ByDim`] of either dimension:
/// `on_dim!(value, x => expr)` is `match value { D2(x) => expr, D3(x) => expr }`.
#[macro_export]
macro_rules! on_dim {
    ($value:expr, $bind:pat => $body:expr) => {
        match $value {
            $crate::map::ByDim::D2($bind) => $body,
            $crate::map::ByDim::D3($bind) => $body,
        }
    };
}

/// As [`on_dim!`], the result kept in the value's dimension:
/// `map_dim!(value, x => expr)` is `match value { D2(x) => D2(expr), D3(x) => D3(expr) }`.
#[macro_export]
macro_rules! map_dim {
    ($value:expr, $bind:pat => $body:expr) => {
        match $value {
            $crate::map::ByDim::D2($bind) => $crate::map::ByDim::D2($body),
            $crate::map::ByDim::D3($bind) => $crate::map::ByDim::D3($body),
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_macros_run_the_arm_of_the_values_dimension() {
        let two: ByDim<[u8; 2], [u8; 3]> = ByDim::D2([1, 2]);
        let three: ByDim<[u8; 2], [u8; 3]> = ByDim::D3([1, 2, 3]);
        assert_eq!(on_dim!(two, a => a.len()), 2);
        assert_eq!(on_dim!(&three, a => a.iter().sum::<u8>()), 6);
        assert_eq!(map_dim!(three, a => a.len()), ByDim::D3(3));
        assert_eq!((two.dimension(), three.dimension()), (2, 3));
        assert_eq!(three.as_ref(), ByDim::D3(&[1, 2, 3]));
    }
}
