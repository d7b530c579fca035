//! The eight f32 lanes the batch computes in, on two instruction sets: the target's baseline
//! through `wide`'s `f32x8` (two SSE halves on x86-64, whose baseline has no AVX), and AVX2 with
//! FMA through `pulp`'s `V3` token, chosen at run time where the processor has it.
//!
//! `wide` picks its instructions when it is compiled, so a program built for the baseline never
//! runs its AVX2 code; `pulp`'s token proves at run time that the processor has the features,
//! which makes its intrinsics safe to call, and its `vectorize` compiles what it inlines for
//! them. So the batch's lane code is generic over [`Isa`], every lane function is
//! `#[inline(always)]` (code outside the AVX2 context is baseline code, where the AVX2
//! intrinsics would be calls), and the batch enters the context once a call.
//!
//! The two sets round differently (AVX2 fuses multiply-adds), by far less than the precision the
//! batch's module docs account for, so both are sound against the exact checks; they may
//! answer differently only for a sphere within a micrometre of touching.

use std::ops::{Add, BitOr, BitOrAssign, Mul, Neg, Sub};

/// States per SIMD chunk.
pub(super) const LANES: usize = 8;

/// The instruction set the batch's chunks run with: [`Simd::Best`] (the default) uses AVX2 and
/// FMA where the processor has them (x86-64-v3: Haswell, Zen and later), [`Simd::Baseline`]
/// never. Both are sound; they may differ only for a sphere within a micrometre of touching.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Simd {
    /// AVX2 and FMA where the processor has them, else the baseline.
    #[default]
    Best,
    /// The target's baseline instructions only (SSE2 on x86-64).
    Baseline,
}

impl Simd {
    /// Whether [`Simd::Best`] runs AVX2 on this processor.
    pub fn avx2_available() -> bool {
        #[cfg(target_arch = "x86_64")]
        return pulp::x86::V3::is_available();
        #[cfg(not(target_arch = "x86_64"))]
        return false;
    }
}

/// Eight f32 lanes with the operations the batch uses.
pub(super) trait Lane:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
{
    /// One truth value per lane.
    type Mask: Mask;
    /// `self · a + b` (fused where the instruction set has it).
    fn mul_add(self, a: Self, b: Self) -> Self;
    fn abs(self) -> Self;
    fn max(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    fn sqrt(self) -> Self;
    fn simd_le(self, other: Self) -> Self::Mask;
    fn simd_gt(self, other: Self) -> Self::Mask;
    fn is_finite(self) -> Self::Mask;
    /// Sine and cosine per lane (Cephes' polynomials after reduction to `[-π/4, π/4]`).
    fn sin_cos(self) -> (Self, Self);
    fn to_array(self) -> [f32; LANES];
}

/// One truth value per lane.
pub(super) trait Mask: Copy + BitOr<Output = Self> + BitOrAssign {
    /// Bit `k` for lane `k`.
    fn to_bitmask(self) -> u32;

    #[inline(always)]
    fn any(self) -> bool {
        self.to_bitmask() != 0
    }

    #[inline(always)]
    fn all(self) -> bool {
        self.to_bitmask() == (1 << LANES) - 1
    }
}

/// An instruction set: makes lane values (which then carry what their operations need).
pub(super) trait Isa: Copy {
    type F: Lane;

    fn splat(self, x: f32) -> Self::F;

    fn load(self, lanes: [f32; LANES]) -> Self::F;

    /// The mask false in every lane.
    #[inline(always)]
    fn none(self) -> <Self::F as Lane>::Mask {
        let zero = self.splat(0.0);
        zero.simd_gt(zero)
    }

    /// Each of three numbers in every lane.
    #[inline(always)]
    fn splat3(self, x: &[f32; 3]) -> [Self::F; 3] {
        [self.splat(x[0]), self.splat(x[1]), self.splat(x[2])]
    }

    /// Each of nine numbers in every lane.
    #[inline(always)]
    fn splat9(self, x: &[f32; 9]) -> [Self::F; 9] {
        arr9(
            #[inline(always)]
            |k| self.splat(x[k]),
        )
    }
}

/// `[f(0), f(1), f(2)]`: unlike `std::array::from_fn` and `map`, whose closures the inliner may
/// leave in functions of their own, outside the AVX2 context (see the module docs).
#[inline(always)]
pub(super) fn arr3<T>(mut f: impl FnMut(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// [`arr3`] for nine.
#[inline(always)]
pub(super) fn arr9<T>(mut f: impl FnMut(usize) -> T) -> [T; 9] {
    [f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8)]
}

/// The target's baseline instructions, through `wide`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Baseline;

impl Isa for Baseline {
    type F = wide::f32x8;

    #[inline(always)]
    fn splat(self, x: f32) -> wide::f32x8 {
        wide::f32x8::splat(x)
    }

    #[inline(always)]
    fn load(self, lanes: [f32; LANES]) -> wide::f32x8 {
        wide::f32x8::from(lanes)
    }
}

impl Lane for wide::f32x8 {
    type Mask = wide::f32x8;

    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        wide::f32x8::mul_add(self, a, b)
    }

    #[inline(always)]
    fn abs(self) -> Self {
        wide::f32x8::abs(self)
    }

    #[inline(always)]
    fn max(self, other: Self) -> Self {
        wide::f32x8::max(self, other)
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        wide::f32x8::min(self, other)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        wide::f32x8::sqrt(self)
    }

    #[inline(always)]
    fn simd_le(self, other: Self) -> Self {
        wide::f32x8::simd_le(self, other)
    }

    #[inline(always)]
    fn simd_gt(self, other: Self) -> Self {
        wide::f32x8::simd_gt(self, other)
    }

    #[inline(always)]
    fn is_finite(self) -> Self {
        wide::f32x8::is_finite(self)
    }

    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        wide::f32x8::sin_cos(self)
    }

    #[inline(always)]
    fn to_array(self) -> [f32; LANES] {
        wide::f32x8::to_array(self)
    }
}

impl Mask for wide::f32x8 {
    #[inline(always)]
    fn to_bitmask(self) -> u32 {
        wide::f32x8::to_bitmask(self)
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx::Avx8;

#[cfg(target_arch = "x86_64")]
mod avx {
    //! AVX2 and FMA through `pulp`'s `V3` token: each value carries the (empty) token, so its
    //! operators can call the intrinsics safely.

    use super::{Isa, LANES, Lane, Mask};
    use core::arch::x86_64::{__m256, __m256i};
    use pulp::bytemuck::cast;
    use pulp::x86::V3;
    use std::ops::{Add, BitOr, BitOrAssign, Mul, Neg, Sub};

    /// Eight f32 lanes in one AVX register.
    #[derive(Clone, Copy)]
    pub(in super::super) struct Avx8 {
        v: __m256,
        s: V3,
    }

    /// One truth value per lane (all bits set for true), in one AVX register.
    #[derive(Clone, Copy)]
    pub(in super::super) struct AvxMask {
        m: __m256,
        s: V3,
    }

    impl std::fmt::Debug for Avx8 {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            self.to_array().fmt(f)
        }
    }

    #[inline(always)]
    fn splat(simd: V3, x: f32) -> __m256 {
        simd.avx._mm256_set1_ps(x)
    }

    #[inline(always)]
    fn int(simd: V3, x: i32) -> __m256i {
        simd.avx._mm256_set1_epi32(x)
    }

    /// `p[2] · x⁴ + (p[1] · x² + p[0])`, as `wide`'s `polynomial_2`.
    #[inline(always)]
    fn poly(simd: V3, p: [f32; 3], x2: __m256, x4: __m256) -> __m256 {
        let fma = simd.fma;
        fma._mm256_fmadd_ps(
            x4,
            splat(simd, p[2]),
            fma._mm256_fmadd_ps(x2, splat(simd, p[1]), splat(simd, p[0])),
        )
    }

    // The `_CMP_*_OQ` predicates of `_mm256_cmp_ps`: ordered, quiet.
    const LE: i32 = 0x12;
    const GT: i32 = 0x1e;
    const EQ: i32 = 0x00;

    impl Avx8 {
        #[inline(always)]
        fn with(self, v: __m256) -> Self {
            Self { v, s: self.s }
        }

        #[inline(always)]
        fn splat(&self, x: f32) -> __m256 {
            self.s.avx._mm256_set1_ps(x)
        }

        #[inline(always)]
        fn mask(self, m: __m256) -> AvxMask {
            AvxMask { m, s: self.s }
        }

        #[inline(always)]
        fn bits(self) -> __m256i {
            self.s.avx._mm256_castps_si256(self.v)
        }
    }

    impl Isa for V3 {
        type F = Avx8;

        #[inline(always)]
        fn splat(self, x: f32) -> Avx8 {
            Avx8 {
                v: self.avx._mm256_set1_ps(x),
                s: self,
            }
        }

        #[inline(always)]
        fn load(self, lanes: [f32; LANES]) -> Avx8 {
            Avx8 {
                v: cast(lanes),
                s: self,
            }
        }
    }

    macro_rules! lane_op {
        ($trait:ident, $method:ident, $intrinsic:ident) => {
            impl $trait for Avx8 {
                type Output = Self;

                #[inline(always)]
                fn $method(self, other: Self) -> Self {
                    self.with(self.s.avx.$intrinsic(self.v, other.v))
                }
            }
        };
    }

    lane_op!(Add, add, _mm256_add_ps);
    lane_op!(Sub, sub, _mm256_sub_ps);
    lane_op!(Mul, mul, _mm256_mul_ps);

    impl Neg for Avx8 {
        type Output = Self;

        #[inline(always)]
        fn neg(self) -> Self {
            self.with(self.s.avx._mm256_xor_ps(self.v, self.splat(-0.0)))
        }
    }

    impl Lane for Avx8 {
        type Mask = AvxMask;

        #[inline(always)]
        fn mul_add(self, a: Self, b: Self) -> Self {
            self.with(self.s.fma._mm256_fmadd_ps(self.v, a.v, b.v))
        }

        #[inline(always)]
        fn abs(self) -> Self {
            self.with(self.s.avx._mm256_andnot_ps(self.splat(-0.0), self.v))
        }

        #[inline(always)]
        fn max(self, other: Self) -> Self {
            self.with(self.s.avx._mm256_max_ps(self.v, other.v))
        }

        #[inline(always)]
        fn min(self, other: Self) -> Self {
            self.with(self.s.avx._mm256_min_ps(self.v, other.v))
        }

        #[inline(always)]
        fn sqrt(self) -> Self {
            self.with(self.s.avx._mm256_sqrt_ps(self.v))
        }

        #[inline(always)]
        fn simd_le(self, other: Self) -> AvxMask {
            self.mask(self.s.avx._mm256_cmp_ps::<LE>(self.v, other.v))
        }

        #[inline(always)]
        fn simd_gt(self, other: Self) -> AvxMask {
            self.mask(self.s.avx._mm256_cmp_ps::<GT>(self.v, other.v))
        }

        /// `x - x` is 0 for a finite `x` and NaN otherwise.
        #[inline(always)]
        fn is_finite(self) -> AvxMask {
            let avx = self.s.avx;
            let d = avx._mm256_sub_ps(self.v, self.v);
            self.mask(avx._mm256_cmp_ps::<EQ>(d, avx._mm256_setzero_ps()))
        }

        /// `wide`'s algorithm (Agner Fog's vector class library, after Cephes), in AVX2 and FMA
        /// as `wide` compiles it for x86-64-v3.
        #[inline(always)]
        fn sin_cos(self) -> (Self, Self) {
            const DP1: f32 = 0.785_156_25 * 2.0;
            const DP2: f32 = 2.418_756_5e-4 * 2.0;
            const DP3: f32 = 3.774_895e-8 * 2.0;
            const S: [f32; 3] = [-1.666_665_5e-1, 8.332_161e-3, -1.951_529_6e-4];
            const C: [f32; 3] = [4.166_664_6e-2, -1.388_731_6e-3, 2.443_315_7e-5];
            // `_MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC`.
            const NEAREST: i32 = 0x08;
            let (simd, avx, avx2, fma) = (self.s, self.s.avx, self.s.avx2, self.s.fma);
            let xa = self.abs().v;
            let y = avx._mm256_round_ps::<NEAREST>(
                avx._mm256_mul_ps(xa, splat(simd, std::f32::consts::FRAC_2_PI)),
            );
            let q = avx._mm256_cvtps_epi32(y);
            let x = fma._mm256_fnmadd_ps(y, splat(simd, DP1), xa);
            let x = fma._mm256_fnmadd_ps(y, splat(simd, DP2), x);
            let x = fma._mm256_fnmadd_ps(y, splat(simd, DP3), x);
            let x2 = avx._mm256_mul_ps(x, x);
            let x4 = avx._mm256_mul_ps(x2, x2);
            let s = fma._mm256_fmadd_ps(poly(simd, S, x2, x4), avx._mm256_mul_ps(x, x2), x);
            let one = splat(simd, 1.0);
            let c = fma._mm256_fmadd_ps(
                poly(simd, C, x2, x4),
                x4,
                fma._mm256_fnmadd_ps(splat(simd, 0.5), x2, one),
            );
            let odd = avx2._mm256_and_si256(q, int(simd, 1));
            let swap = avx._mm256_castsi256_ps(avx2._mm256_cmpeq_epi32(odd, int(simd, 1)));
            let overflow = avx._mm256_and_ps(
                avx._mm256_castsi256_ps(avx2._mm256_cmpgt_epi32(q, int(simd, 0x200_0000))),
                self.with(xa).is_finite().m,
            );
            let s = avx._mm256_blendv_ps(s, avx._mm256_setzero_ps(), overflow);
            let c = avx._mm256_blendv_ps(c, one, overflow);
            let sin = avx._mm256_blendv_ps(s, c, swap);
            let cos = avx._mm256_blendv_ps(c, s, swap);
            let sin_sign = avx2._mm256_and_si256(
                avx2._mm256_xor_si256(avx2._mm256_slli_epi32::<30>(q), self.bits()),
                int(simd, i32::MIN),
            );
            let sin = avx._mm256_xor_ps(sin, avx._mm256_castsi256_ps(sin_sign));
            let cos_sign = avx2._mm256_slli_epi32::<30>(
                avx2._mm256_and_si256(avx2._mm256_add_epi32(q, int(simd, 1)), int(simd, 2)),
            );
            let cos = avx._mm256_xor_ps(cos, avx._mm256_castsi256_ps(cos_sign));
            let finite = self.is_finite().m;
            let nan = splat(simd, f32::NAN);
            (
                self.with(avx._mm256_blendv_ps(nan, sin, finite)),
                self.with(avx._mm256_blendv_ps(nan, cos, finite)),
            )
        }

        #[inline(always)]
        fn to_array(self) -> [f32; LANES] {
            cast(self.v)
        }
    }

    impl Mask for AvxMask {
        #[inline(always)]
        fn to_bitmask(self) -> u32 {
            self.s.avx._mm256_movemask_ps(self.m) as u32
        }
    }

    impl BitOr for AvxMask {
        type Output = Self;

        #[inline(always)]
        fn bitor(self, other: Self) -> Self {
            Self {
                m: self.s.avx._mm256_or_ps(self.m, other.m),
                s: self.s,
            }
        }
    }

    impl BitOrAssign for AvxMask {
        #[inline(always)]
        fn bitor_assign(&mut self, other: Self) {
            *self = *self | other;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The lanes of `isa` for `angles` against f64's sine and cosine.
    fn sin_cos_close<S: Isa>(isa: S, angles: [f32; LANES]) {
        let (s, c) = isa.load(angles).sin_cos();
        let (s, c) = (s.to_array(), c.to_array());
        for k in 0..LANES {
            let a = f64::from(angles[k]);
            assert!(
                (f64::from(s[k]) - a.sin()).abs() < 3e-7,
                "sin {a}: {}",
                s[k]
            );
            assert!(
                (f64::from(c[k]) - a.cos()).abs() < 3e-7,
                "cos {a}: {}",
                c[k]
            );
        }
    }

    proptest! {
        #[test]
        fn sin_cos_within_a_few_ulp(angles in proptest::array::uniform8(-1e3f32..1e3f32)) {
            sin_cos_close(Baseline, angles);
            #[cfg(target_arch = "x86_64")]
            if let Some(v3) = pulp::x86::V3::try_new() {
                v3.vectorize(|| sin_cos_close(v3, angles));
            }
        }

        #[test]
        fn the_instruction_sets_agree(
            a in proptest::array::uniform8(-10f32..10f32),
            b in proptest::array::uniform8(-10f32..10f32),
        ) {
            #[cfg(target_arch = "x86_64")]
            if let Some(v3) = pulp::x86::V3::try_new() {
                let base = mix(Baseline, a, b);
                let avx = v3.vectorize(|| mix(v3, a, b));
                for k in 0..LANES {
                    prop_assert!((base.0[k] - avx.0[k]).abs() <= 1e-4 * (1.0 + base.0[k].abs()));
                }
                prop_assert_eq!((base.1, base.2), (avx.1, avx.2));
            }
        }
    }

    /// Every lane operation on `a` and `b`, mixed, and two masks.
    fn mix<S: Isa>(isa: S, a: [f32; LANES], b: [f32; LANES]) -> ([f32; LANES], u32, u32) {
        let (x, y) = (isa.load(a), isa.load(b));
        let (s, c) = x.sin_cos();
        let v = (x * y - y).mul_add(s, -c).abs().max(y.min(x)) + (x * x + y * y).sqrt();
        let m = (x.simd_gt(y) | y.simd_le(isa.splat(0.0))).to_bitmask();
        let f = (x * isa.splat(1e38)).is_finite().to_bitmask();
        (v.to_array(), m, f)
    }

    #[test]
    fn masks() {
        fn check<S: Isa>(isa: S) {
            let a = isa.load(std::array::from_fn(|k| k as f32));
            assert_eq!(a.simd_gt(isa.splat(5.0)).to_bitmask(), 0b1100_0000);
            assert_eq!(a.simd_le(isa.splat(1.0)).to_bitmask(), 0b0000_0011);
            assert!(a.is_finite().all() && !isa.none().any());
            let mut m = isa.none();
            m |= a.simd_le(isa.splat(0.0));
            assert_eq!(m.to_bitmask(), 1);
            let odd = isa.load([0.0, f32::NAN, 1.0, f32::INFINITY, -1.0, 0.0, 0.0, 0.0]);
            assert_eq!(odd.is_finite().to_bitmask(), 0b1111_0101);
        }
        check(Baseline);
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            v3.vectorize(|| check(v3));
        }
    }
}
