//! Table look-up: multilinear interpolation on gridded tables in N dimensions, and scattered
//! (ungridded) data.

use crate::parse::Interpolate;

/// Most dimensions of a gridded table (2^N corners are visited).
pub(crate) const MAX_GRID_DIMS: usize = 16;
/// Most dimensions of an ungridded table (an (N+1)² linear system is solved per look-up).
pub(crate) const MAX_UNGRIDDED_DIMS: usize = 8;

/// Where one input falls in one breakpoint set: the interval index and the fraction (in [0, 1]
/// inside the table, outside it when extrapolating). Kept in the workspace between evaluations:
/// the index is where the next search starts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Located {
    pub i: usize,
    pub t: f64,
}

/// One (breakpoint set, input, input limits, extrapolation, interpolation mode) combination.
/// Tables that share all of these (DAVE-ML `breakpointDef` reuse: most F-16 tables are over the
/// same α breakpoints) share one locator, so the search runs once per evaluation, not per table.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Locator {
    /// Slot of the independent variable.
    pub slot: usize,
    /// Range of the breakpoints in the model's breakpoint pool.
    pub bp_start: usize,
    pub bp_len: usize,
    /// Input limits from the independentVarRef `min`/`max` attributes (±∞ when absent).
    pub lo: f64,
    pub hi: f64,
    /// Whether to extrapolate linearly below the first / above the last breakpoint; otherwise
    /// the input is held at the end breakpoint.
    pub extrap_lo: bool,
    pub extrap_hi: bool,
    pub mode: Interpolate,
}

/// Largest i with bp[i] <= x, kept in [0, n-2] (n >= 2): the reference search.
#[inline]
pub(crate) fn search(bp: &[f64], x: f64) -> usize {
    let n = bp.len();
    // For short tables a linear scan beats a binary search.
    if n <= 16 {
        let mut i = 0;
        while i + 2 < n && bp[i + 1] <= x {
            i += 1;
        }
        i
    } else {
        bp.partition_point(|&b| b <= x).saturating_sub(1).min(n - 2)
    }
}

/// `search(bp, x)`, trying the interval `hint` first: when it brackets x (with the same end
/// rules as the search) it is the search's answer, so the result is identical either way.
#[inline]
pub(crate) fn search_from(bp: &[f64], x: f64, hint: usize) -> usize {
    let n = bp.len();
    if hint + 1 < n && (hint == 0 || bp[hint] <= x) && (hint + 2 == n || x < bp[hint + 1]) {
        hint
    } else {
        search(bp, x)
    }
}

impl Locator {
    /// Locate the input in `values`, starting the search at the interval `hint`.
    #[inline]
    pub fn locate(&self, pool: &[f64], values: &[f64], hint: usize) -> Located {
        let mut x = values[self.slot];
        if x.is_nan() {
            return Located { i: 0, t: f64::NAN };
        }
        if x < self.lo {
            x = self.lo;
        }
        if x > self.hi {
            x = self.hi;
        }
        let bp = &pool[self.bp_start..self.bp_start + self.bp_len];
        if bp.len() < 2 {
            return Located { i: 0, t: 0.0 };
        }
        let i = search_from(bp, x, hint);
        let (b0, b1) = (bp[i], bp[i + 1]);
        let mut t = (x - b0) / (b1 - b0);
        if t < 0.0 && !self.extrap_lo {
            t = 0.0;
        }
        if t > 1.0 && !self.extrap_hi {
            t = 1.0;
        }
        t = match self.mode {
            Interpolate::Linear => t,
            Interpolate::Discrete => {
                if t >= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Interpolate::Floor => {
                if t >= 1.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Interpolate::Ceiling => {
                if t > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
        };
        Located { i, t }
    }
}

/// One independent variable of a gridded function.
#[derive(Debug, Clone)]
pub(crate) struct GridDim {
    /// Index of the locator (and of its result in the workspace).
    pub loc: usize,
    pub bp_len: usize,
    /// Stride of this dimension in the data (row-major, last breakpoint fastest).
    pub stride: usize,
}

#[derive(Debug, Clone)]
pub(crate) struct GriddedFn {
    pub dims: Vec<GridDim>,
    /// Where the data starts in the model's table pool.
    pub start: usize,
}

/// 1-D linear interpolation of `data` at an interval already located.
#[inline]
pub(crate) fn lerp1(data: &[f64], Located { i, t }: Located) -> f64 {
    let y0 = data[i];
    if t == 0.0 {
        return y0;
    }
    let y1 = data[i + 1];
    y0 + t * (y1 - y0)
}

/// Bilinear interpolation (both dimensions with two or more breakpoints): `base` is the corner
/// (i0, i1), `stride` the first dimension's stride.
#[inline]
pub(crate) fn lerp2(data: &[f64], base: usize, stride: usize, t0: f64, t1: f64) -> f64 {
    let (y00, y01) = (data[base], data[base + 1]);
    let (y10, y11) = (data[base + stride], data[base + stride + 1]);
    let a = y00 + t1 * (y01 - y00);
    let b = y10 + t1 * (y11 - y10);
    a + t0 * (b - a)
}

impl GriddedFn {
    /// Interpolate, the inputs already located (`locs`, indexed by `GridDim::loc`); `pool` is
    /// the model's table pool.
    pub fn eval(&self, pool: &[f64], locs: &[Located]) -> f64 {
        let data = &pool[self.start..];
        match self.dims.as_slice() {
            [d] => lerp1(data, locs[d.loc]),
            [d0, d1] => {
                let Located { i: i0, t: t0 } = locs[d0.loc];
                let Located { i: i1, t: t1 } = locs[d1.loc];
                let base = i0 * d0.stride + i1;
                if d1.bp_len > 1 && d0.bp_len > 1 {
                    return lerp2(data, base, d0.stride, t0, t1);
                }
                let y00 = data[base];
                let (y01, y10, y11) = if d1.bp_len > 1 {
                    (data[base + 1], y00, data[base + 1])
                } else if d0.bp_len > 1 {
                    (y00, data[base + d0.stride], data[base + d0.stride])
                } else {
                    (y00, y00, y00)
                };
                let a = y00 + t1 * (y01 - y00);
                let b = y10 + t1 * (y11 - y10);
                a + t0 * (b - a)
            }
            _ => self.eval_n(data, locs),
        }
    }

    fn eval_n(&self, data: &[f64], locs: &[Located]) -> f64 {
        let n = self.dims.len().min(MAX_GRID_DIMS);
        let mut t = [0.0_f64; MAX_GRID_DIMS];
        let mut base = 0usize;
        for (k, d) in self.dims.iter().take(n).enumerate() {
            let Located { i, t: tk } = locs[d.loc];
            if tk.is_nan() {
                return f64::NAN;
            }
            base += i * d.stride;
            t[k] = tk;
        }
        let mut sum = 0.0;
        for mask in 0usize..(1usize << n) {
            let mut w = 1.0;
            let mut off = base;
            for (k, d) in self.dims.iter().take(n).enumerate() {
                if mask >> k & 1 == 1 {
                    w *= t[k];
                    off += d.stride;
                } else {
                    w *= 1.0 - t[k];
                }
            }
            if w != 0.0 {
                sum += w * data[off];
            }
        }
        sum
    }
}

/// One independent variable of an ungridded function.
#[derive(Debug, Clone)]
pub(crate) struct ScatterDim {
    pub slot: usize,
    /// Effective input limits: the independentVarRef `min`/`max`, tightened to the data's
    /// extent on the sides where extrapolation is not allowed.
    pub lo: f64,
    pub hi: f64,
    /// 1/(extent of the data in this dimension), to make distances unit-free.
    pub inv_scale: f64,
}

/// Scattered data. S-119 leaves the interpolation of ungridded data to the implementer:
///
/// - one dimension: the points are sorted and interpolated piecewise-linearly (exact);
/// - N ≥ 2 dimensions: a moving-least-squares affine fit with inverse-square-distance weights
///   over all points (distances normalised by each dimension's extent). It passes through
///   every data point, reproduces affine data exactly, and is continuous; it is *not* the
///   linear interpolation over a Delaunay triangulation that some tools use, so inside the
///   hull of non-affine data results differ from those tools.
#[derive(Debug, Clone)]
pub(crate) struct UngriddedFn {
    pub dims: Vec<ScatterDim>,
    /// Row-major: each point is `dims.len()` coordinates then the value.
    pub points: Vec<f64>,
}

impl UngriddedFn {
    pub fn eval(&self, values: &[f64]) -> f64 {
        let n = self.dims.len();
        let row = n + 1;
        let mut x = [0.0_f64; MAX_UNGRIDDED_DIMS];
        for (k, d) in self.dims.iter().enumerate().take(MAX_UNGRIDDED_DIMS) {
            let mut v = values[d.slot];
            if v < d.lo {
                v = d.lo;
            }
            if v > d.hi {
                v = d.hi;
            }
            x[k] = v;
        }
        if x.iter().take(n).any(|v| v.is_nan()) {
            return f64::NAN;
        }
        if n == 1 {
            return self.eval_1d(x[0]);
        }
        // Weighted normal equations for y ≈ c0 + Σ c_k (x_ik − x_k); the answer is c0.
        const M: usize = MAX_UNGRIDDED_DIMS + 1;
        let mut a = [[0.0_f64; M + 1]; M];
        let mut wsum = 0.0;
        let mut wy = 0.0;
        let mut phi = [0.0_f64; M];
        for p in self.points.chunks_exact(row) {
            let mut d2 = 0.0;
            phi[0] = 1.0;
            for k in 0..n {
                let dx = p[k] - x[k];
                phi[k + 1] = dx;
                let s = dx * self.dims[k].inv_scale;
                d2 += s * s;
            }
            let y = p[n];
            if d2 == 0.0 {
                return y;
            }
            let w = 1.0 / d2;
            wsum += w;
            wy += w * y;
            for r in 0..=n {
                for c in 0..=n {
                    a[r][c] += w * phi[r] * phi[c];
                }
                a[r][n + 1] += w * phi[r] * y;
            }
        }
        solve_first(&mut a, n + 1).unwrap_or(wy / wsum)
    }

    fn eval_1d(&self, x: f64) -> f64 {
        // Points are sorted by coordinate at compile time.
        let p = &self.points;
        let m = p.len() / 2;
        if m == 1 {
            return p[1];
        }
        let mut i = 0;
        while i + 2 < m && p[2 * (i + 1)] <= x {
            i += 1;
        }
        let (x0, y0, x1, y1) = (p[2 * i], p[2 * i + 1], p[2 * i + 2], p[2 * i + 3]);
        y0 + (x - x0) / (x1 - x0) * (y1 - y0)
    }
}

/// Gaussian elimination with partial pivoting on the augmented `size × (size+1)` system; the
/// first unknown, or `None` if the system is (numerically) singular.
fn solve_first<const M: usize, const C: usize>(a: &mut [[f64; C]; M], size: usize) -> Option<f64> {
    let rhs = size;
    let scale = (0..size).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    if scale == 0.0 {
        return None;
    }
    for col in 0..size {
        let mut piv = col;
        for r in col + 1..size {
            if a[r][col].abs() > a[piv][col].abs() {
                piv = r;
            }
        }
        if a[piv][col].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(col, piv);
        let (top, bottom) = a.split_at_mut(col + 1);
        let pivot = &top[col];
        for row in bottom.iter_mut().take(size - col - 1) {
            let f = row[col] / pivot[col];
            if f != 0.0 {
                for (x, p) in row[col..=rhs].iter_mut().zip(&pivot[col..=rhs]) {
                    *x -= f * p;
                }
            }
        }
    }
    let mut sol = [0.0_f64; M];
    for r in (0..size).rev() {
        let mut s = a[r][rhs];
        for c in r + 1..size {
            s -= a[r][c] * sol[c];
        }
        sol[r] = s / a[r][r];
    }
    let v = sol[0];
    if v.is_finite() { Some(v) } else { None }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inputs that probe every interval of `bp`: each breakpoint exactly, one ulp either side,
    /// mid-points, far outside on both sides, ±∞.
    fn probes(bp: &[f64]) -> Vec<f64> {
        let mut x = vec![f64::NEG_INFINITY, f64::INFINITY, -1e300, 1e300];
        for w in bp.windows(2) {
            x.push(0.5 * (w[0] + w[1]));
        }
        for &b in bp {
            x.extend([b, b.next_down(), b.next_up()]);
        }
        x.extend([bp[0] - 10.0, bp[bp.len() - 1] + 10.0]);
        x
    }

    /// The interval search starting from any remembered interval — right, wrong, or out of
    /// range (a workspace of another model) — gives exactly the search's answer.
    #[test]
    fn search_from_any_hint_equals_the_search() {
        let short: Vec<f64> = vec![-10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0];
        let long: Vec<f64> = (0..40).map(|k| f64::from(k) * 0.25 - 3.0).collect(); // binary
        for bp in [vec![1.0, 2.0], short, long] {
            for x in probes(&bp) {
                let want = search(&bp, x);
                for hint in 0..bp.len() + 3 {
                    assert_eq!(
                        search_from(&bp, x, hint),
                        want,
                        "bp {bp:?} x {x} hint {hint}"
                    );
                }
            }
        }
    }

    /// Located (index and fraction, bit for bit) with a remembered interval equals the
    /// uncached look-up (hint 0 and a fresh search) at interval edges, exact breakpoints and
    /// extrapolation on both sides, for every extrapolation and interpolation mode and with
    /// input limits.
    #[test]
    fn cached_locate_equals_uncached() {
        let pool = [-10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0];
        let modes = [
            Interpolate::Linear,
            Interpolate::Discrete,
            Interpolate::Floor,
            Interpolate::Ceiling,
        ];
        let limits = [(f64::NEG_INFINITY, f64::INFINITY), (-7.0, 12.5)];
        for mode in modes {
            for (lo, hi) in limits {
                for (extrap_lo, extrap_hi) in
                    [(false, false), (true, false), (false, true), (true, true)]
                {
                    let l = Locator {
                        slot: 0,
                        bp_start: 0,
                        bp_len: pool.len(),
                        lo,
                        hi,
                        extrap_lo,
                        extrap_hi,
                        mode,
                    };
                    // The remembered interval is whatever the previous input left: walk the
                    // probes in order and in reverse, carrying the hint like a workspace does.
                    let xs = probes(&pool);
                    for seq in [xs.clone(), xs.iter().rev().copied().collect()] {
                        let mut hint = 0;
                        for x in seq {
                            let cached = l.locate(&pool, &[x], hint);
                            let i = search(&pool, x.clamp(lo, hi));
                            let fresh = l.locate(&pool, &[x], i);
                            let cold = l.locate(&pool, &[x], 0);
                            assert_eq!(cached.i, fresh.i, "x {x}");
                            assert_eq!(cached.t.to_bits(), fresh.t.to_bits(), "x {x}");
                            assert_eq!(cached.i, cold.i, "x {x}");
                            assert_eq!(cached.t.to_bits(), cold.t.to_bits(), "x {x}");
                            hint = cached.i;
                        }
                    }
                }
            }
        }
        // Extrapolation really happens on both sides (linear, extrapolate both): t < 0 below the
        // first breakpoint, t > 1 above the last. (-20 − (−10))/5 = −2; (30 − 15)/5 = 3.
        let both = Locator {
            slot: 0,
            bp_start: 0,
            bp_len: pool.len(),
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            extrap_lo: true,
            extrap_hi: true,
            mode: Interpolate::Linear,
        };
        assert_eq!(both.locate(&pool, &[-20.0], 4), Located { i: 0, t: -2.0 });
        assert_eq!(both.locate(&pool, &[30.0], 0), Located { i: 5, t: 3.0 });
        // An exact interior breakpoint starts the upper interval: 5 is bp[3], t = 0.
        assert_eq!(both.locate(&pool, &[5.0], 5), Located { i: 3, t: 0.0 });
        // The last breakpoint stays in the last interval: t = 1.
        assert_eq!(both.locate(&pool, &[20.0], 0), Located { i: 5, t: 1.0 });
    }
}
