//! Four frequencies of a batch solve as one scalar of the tree elimination.

use faer::c64;

use crate::tree::Scalar;

/// Frequencies eliminated side by side by [`super::kernel::DynamicStiffness::solve_many`].
pub(super) const LANES: usize = 4;

/// One complex value per frequency of a [`super::kernel::DynamicStiffness::solve_many`] batch: the elimination runs on
/// these element-wise, so the lanes' chains of dependent operations interleave. Real and imaginary parts
/// are separate arrays, so that each operation is the same on every lane (two SSE2 vectors of two), not a
/// complex product per lane.
#[derive(Clone, Copy, Debug)]
pub(super) struct Lanes {
    pub(super) re: [f64; LANES],
    pub(super) im: [f64; LANES],
}

impl Lanes {
    #[inline(always)]
    pub(super) fn from_fn(mut f: impl FnMut(usize) -> c64) -> Lanes {
        let mut v = Lanes::ZERO;
        for l in 0..LANES {
            let z = f(l);
            (v.re[l], v.im[l]) = (z.re, z.im);
        }
        v
    }

    /// Lane `l` as a complex number.
    #[inline(always)]
    pub(super) fn lane(&self, l: usize) -> c64 {
        c64::new(self.re[l], self.im[l])
    }
}

impl std::ops::Mul for Lanes {
    type Output = Lanes;
    /// As c64's product in each lane: (a c - b d) + i (a d + b c).
    #[inline(always)]
    fn mul(self, o: Lanes) -> Lanes {
        let mut v = Lanes::ZERO;
        for l in 0..LANES {
            v.re[l] = self.re[l] * o.re[l] - self.im[l] * o.im[l];
            v.im[l] = self.re[l] * o.im[l] + self.im[l] * o.re[l];
        }
        v
    }
}

impl std::ops::Sub for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn sub(self, o: Lanes) -> Lanes {
        let mut v = self;
        v -= o;
        v
    }
}

impl std::ops::SubAssign for Lanes {
    #[inline(always)]
    fn sub_assign(&mut self, o: Lanes) {
        for l in 0..LANES {
            self.re[l] -= o.re[l];
            self.im[l] -= o.im[l];
        }
    }
}

impl Scalar for Lanes {
    const ZERO: Lanes = Lanes { re: [0.0; LANES], im: [0.0; LANES] };
    /// As c64's reciprocal in each lane: conj(z) / |z|^2, one real division.
    #[inline(always)]
    fn recip(self) -> Lanes {
        let mut v = Lanes::ZERO;
        for l in 0..LANES {
            let s = 1.0 / (self.re[l] * self.re[l] + self.im[l] * self.im[l]);
            v.re[l] = self.re[l] * s;
            v.im[l] = -self.im[l] * s;
        }
        v
    }
}
