//! The pinned random-number algorithms of windaxis — Monte Carlo campaigns
//! (docs/scenario-format.md, "Sweeps") and turbulence (docs/wind-and-turbulence.md) — written
//! out here so that a seed means the same draws forever, whatever the dependencies:
//!
//! - [`SplitMix64`] (Steele, Lea & Flood 2014; Vigna's `splitmix64.c`) derives seeds;
//! - [`Xoshiro256StarStar`] (Blackman & Vigna 2018, `xoshiro256starstar.c` 1.0) draws;
//! - [`run_rng`]: the generator of sample `k` of a campaign seeded with `seed` is xoshiro256**
//!   whose state is the first four SplitMix64 outputs seeded with `r_k`, where `r_k` is output
//!   `k` (0-based) of SplitMix64 seeded with `seed`. Each run's generator depends only on
//!   (seed, k), so draws are independent of the thread count and of the run order.

/// SplitMix64: `state += 0x9E3779B97F4A7C15`, then the output mix.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

fn splitmix_mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        splitmix_mix(self.state)
    }

    /// Output `k` (0-based) of the generator seeded with `seed`, without the k steps before it.
    pub fn nth(seed: u64, k: u64) -> u64 {
        splitmix_mix(seed.wrapping_add(GOLDEN_GAMMA.wrapping_mul(k.wrapping_add(1))))
    }
}

/// xoshiro256** 1.0.
#[derive(Debug, Clone)]
pub struct Xoshiro256StarStar {
    s: [u64; 4],
}

impl Xoshiro256StarStar {
    /// The generator with this raw state (must not be all zero).
    pub fn from_state(s: [u64; 4]) -> Self {
        Xoshiro256StarStar { s }
    }

    /// The state filled with four SplitMix64 outputs, as the algorithm's authors recommend. The
    /// outputs are distinct (the mix is a bijection of distinct states), so never all zero.
    pub fn from_splitmix(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        Xoshiro256StarStar {
            s: [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()],
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1): the top 53 bits × 2⁻⁵³.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal by Box–Muller, cosine branch: √(−2 ln(1 − u₁)) · cos(2π u₂), two draws
    /// per value (1 − u₁ ∈ (0, 1], so the logarithm is finite).
    pub fn next_standard_normal(&mut self) -> f64 {
        let u1 = self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The generator of Monte Carlo sample `k` of a campaign seeded with `seed` (module docs).
pub fn run_rng(seed: u64, k: u64) -> Xoshiro256StarStar {
    Xoshiro256StarStar::from_splitmix(SplitMix64::nth(seed, k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_reference_outputs() {
        // Seed 1234567: the reference sequence of Vigna's splitmix64.c as published on Rosetta
        // Code, "Pseudo-random numbers/Splitmix64".
        let mut g = SplitMix64::new(1234567);
        let expected = [
            6457827717110365317,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for (k, e) in expected.iter().enumerate() {
            assert_eq!(g.next_u64(), *e);
            assert_eq!(SplitMix64::nth(1234567, k as u64), *e);
        }
    }

    #[test]
    fn xoshiro256starstar_reference_outputs() {
        // State {1, 2, 3, 4}: the first ten outputs of the reference C implementation
        // (xoshiro256starstar.c), as used by rand_xoshiro's and other ports' reference tests.
        let mut g = Xoshiro256StarStar::from_state([1, 2, 3, 4]);
        let expected: [u64; 10] = [
            11520,
            0,
            1509978240,
            1215971899390074240,
            1216172134540287360,
            607988272756665600,
            16172922978634559625,
            8476171486693032832,
            10595114339597558777,
            2904607092377533576,
        ];
        for e in expected {
            assert_eq!(g.next_u64(), e);
        }
    }

    #[test]
    fn run_generators_are_pinned_and_distinct() {
        // run_rng(seed, k) is xoshiro256** seeded by SplitMix64 from output k of SplitMix64(seed).
        let mut a = run_rng(1234567, 2);
        let mut b = Xoshiro256StarStar::from_splitmix(9817491932198370423);
        for _ in 0..4 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        assert_ne!(run_rng(7, 0).next_u64(), run_rng(7, 1).next_u64());
        assert_ne!(run_rng(7, 0).next_u64(), run_rng(8, 0).next_u64());
    }

    #[test]
    fn normal_draws_have_unit_moments() {
        // 200 000 Box–Muller draws: mean 0 ± 5σ/√n, variance 1 ± 5·√(2/n) (normal theory).
        let mut g = run_rng(42, 0);
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let z = g.next_standard_normal();
            sum += z;
            sum2 += z * z;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "{var}");
        assert!((0..1000).all(|_| (0.0..1.0).contains(&g.next_f64())));
    }
}
