//! z^n for many positive z and one n, four at a time: exp(n ln z) in plain IEEE arithmetic
//! with two small tables (no fused multiply–add, no libm), so every CPU and every lane width
//! gives the same bits. The SCM needs z^n at every contact node every step (Bekker's
//! p = k z^n), and the libm `pow` was 5 % of the single-wheel step. [`powf1`] also takes
//! every other power of the pressure law (a loose layer's, its work's, a flexible rim's trial
//! stresses) and of the γ field (its kernel and sharpening): libm's `pow` was 9 % of the
//! exomars drawbar step's instructions, most of it in the rim solve.
//!
//! The scheme (two tables of 128 hi/lo pairs, 4 KiB, computed at 200 bits with mpmath by
//! `tools/powf_tables.py`, and checked against libm and against themselves by the tests):
//! - ln z: z = m 2^e with m in [1, 2); the top 7 bits of m pick c = 1 + (i + ½)/128, and
//!   ln z = e ln 2 + ln c + 2 atanh(s), s = (m − c)/(m + c), |s| ≤ 2^−9, whose series to s⁵
//!   leaves below 4e-20. ln 2 and ln c are each a multiple of 2^−32 plus a small rest, so the
//!   large part e ln2_hi + ln c_hi is exact and only the rest (below 0.0041) is rounded.
//! - n ln z is kept in two parts: n's top 10 bits times that 42-bit large part is exact. The
//!   rounding of ln z and of n ln z, an error growing with |n ln z| (up to 2.2e-16 |n ln z|
//!   relative), is gone.
//! - e^y: y = (k/128) ln 2 + r with k from the bits of y · 128/ln 2 + 1.5·2^52 (a rounding to
//!   a whole number without the integer conversions AVX2 lacks), |r| ≤ ln2/256; e^r − 1 by its
//!   Taylor series to r⁵ (the next term is below 6e-19), times 2^(j/128) from the table as
//!   hi + lo, times 2^(k div 128) put in the exponent field.
//!
//! That is 6 polynomial steps and one division where the table-free version took 24 steps
//! (an atanh series to s²³, a Taylor series to r¹³), two divisions and a floor. Measured on
//! the single-wheel benchmark (1.5 s, callgrind): 1.605 G → 1.592 G instructions in all. The
//! Janosi factor gains it all: its loop over the contact nodes ran 237 instructions per four
//! nodes and runs 171 (computed lane by lane then, as its call site's last chunk of nodes
//! could be short); the call site now takes whole fours apart from the remainder, so its
//! lanes vectorise too (a further 1.583 G → 1.577 G). z^n, four lanes in AVX2 registers, gains
//! nothing (221 → 224 per four nodes): the compiler loads the table rows lane by lane (no
//! gather instruction) and shuffles them into place, which costs what the shorter series
//! save, and n ln z in two parts adds a few operations.
//!
//! Deterministic: +, −, ×, ÷ are correctly rounded by IEEE 754 whatever the lane width, Rust
//! contracts nothing into a fused multiply–add, the table loads and the bit operations are
//! exact, and only round-to-nearest (the default) is assumed. The AVX2 build and the baseline
//! one give the same bits (tested).
//!
//! Accuracy: within 2.5e-16 (1 + |n ln z|) relative of `f64::powf` (tested over z in
//! [1e-9, 1e5] and 21 exponents from −5 to 11, 199 080 cases, worst 0.88 of the bound); in
//! fact nearly always correctly rounded. Of the first test's 67 720 cases (z in [1e-9, 10], n
//! in [0.3, 2.5]) 188 differed from libm, each by one ulp, and in 37 of them ours is the
//! correctly rounded one (mpmath); the table-free version differed in 52 671, by up to 35 ulp.
//! That test's worst figure, 0.85 of the bound, is one of libm's (1.0844060068984134^0.3). The
//! soil's own parameters are known to a few per cent. Lanes outside the fast path's range (z
//! not a positive normal number, or |n ln z| ≥ 700) take `f64::powf`.

use std::f64::consts::{LN_2, SQRT_2};

/// ln 2 split for the reductions (fdlibm's constants): `LN2_HI` is a multiple of 2^−32 (32
/// significant bits), so k · LN2_HI is exact for |k| < 2^21 and so is e · LN2_HI + ln c_hi.
const LN2_HI: f64 = 0.693_147_180_369_123_8;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// Largest |n ln z| the fast path takes (2^k stays a normal number).
const Y_MAX: f64 = 700.0;

/// 2^52: or-ed into the bits of a whole number below 2^52, it gives 2^52 plus that number.
const TWO52: f64 = 4_503_599_627_370_496.0;

/// The mantissa field, 1.0's bits, the 7 top mantissa bits (the table index) and half their
/// step (1/256): c = 1 + (i + ½)/128 from z's bits.
const MANTISSA: u64 = 0x000f_ffff_ffff_ffff;
const ONE: u64 = 0x3ff0_0000_0000_0000;
const LN_INDEX: u64 = 0x000f_e000_0000_0000;
const LN_HALF_STEP: u64 = 1 << 44;

/// n's bits below its top 10 (so n_hi · ln z_hi, 10 by 42 bits, is exact).
const N_LOW_BITS: u64 = (1 << 43) - 1;

/// 128/ln 2 for k (its rounding only moves r within its range) and ln2/128 split exactly as
/// `LN2_HI`/`LN2_LO` (a division by a power of two).
const INV_STEP: f64 = 128.0 / LN_2;
const STEP_HI: f64 = LN2_HI / 128.0;
const STEP_LO: f64 = LN2_LO / 128.0;
/// 1.5 · 2^52 + 1023 · 128: adding y · 128/ln 2 (|·| < 129 300) rounds it to a whole number k
/// and leaves 2^51 + 1023 · 128 + k (positive for |y| ≤ 700) in the mantissa field: j = k mod
/// 128 in the low 7 bits, the biased exponent 1023 + k div 128 in the 11 above.
const SHIFTER: f64 = 6_755_399_441_055_744.0 + 1023.0 * 128.0;

/// The row of [`LN_C`] for z: its top 7 mantissa bits.
#[inline(always)]
fn ln_row(z: f64) -> [f64; 2] {
    LN_C[((z.to_bits() >> 45) & 127) as usize]
}

/// ln z of a positive normal z as hi + lo, hi a multiple of 2^−32 below 2^10 in size (42
/// significant bits at most), |lo| < 0.0041 (see the module), given z's [`ln_row`].
/// Branch-free, so that four lanes vectorise.
#[inline(always)]
fn ln(z: f64, [c_hi, c_lo]: [f64; 2]) -> (f64, f64) {
    let bits = z.to_bits();
    // the exponent as a float, exactly: (2^52 + E) − (2^52 + 1023)
    let e = f64::from_bits((bits >> 52) | TWO52.to_bits()) - (TWO52 + 1023.0);
    let m = f64::from_bits((bits & MANTISSA) | ONE);
    let c = f64::from_bits((bits & LN_INDEX) | ONE | LN_HALF_STEP);
    // m − c is exact (Sterbenz); m + c may lose m's last bit, which moves s by 2^−53 relative
    let s = (m - c) / (m + c);
    let (s2, t) = (s * s, s + s);
    // 2 atanh s = t (1 + s²/3 + s⁴/5) + O(s⁷)
    let p = s2 * (1.0 / 3.0 + s2 * 0.2);
    (e * LN2_HI + c_hi, (e * LN2_LO + c_lo) + (t + t * p))
}

/// n as hi + lo with n's top 10 bits in hi (both exact).
#[inline(always)]
fn split(n: f64) -> (f64, f64) {
    let hi = f64::from_bits(n.to_bits() & !N_LOW_BITS);
    (hi, n - hi)
}

/// k ln2/128 nearest y: the shifted sum t (k in its bits, see [`SHIFTER`]) and k as a float.
#[inline(always)]
fn reduce(y: f64) -> (f64, f64) {
    let t = y * INV_STEP + SHIFTER;
    (t, t - SHIFTER)
}

/// The row of [`EXP2`] for t from [`reduce`]: j = k mod 128.
#[inline(always)]
fn exp_row(t: f64) -> [f64; 2] {
    EXP2[(t.to_bits() & 127) as usize]
}

/// e^(k ln2/128 + r) for t from [`reduce`] (|k| < 2^17), its [`exp_row`] and |r| ≤ ln2/256
/// (+ rounding): 2^(k div 128) · 2^(j/128) · e^r, e^r − 1 by its Taylor series to r⁵.
/// Branch-free.
#[inline(always)]
fn exp_reduced(t: f64, r: f64, [t_hi, t_lo]: [f64; 2]) -> f64 {
    // the biased exponent, bits 7–17 of the mantissa field, moved to bits 52–62
    let scale = f64::from_bits((t.to_bits() << 45) & 0x7ff0_0000_0000_0000);
    let r2 = r * r;
    let q = r + r2 * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0))));
    (t_hi + (t_lo + t_hi * q)) * scale
}

/// n ln z as y_hi + y_lo, from ln z = hi + lo and n = n_hi + n_lo: y_hi is exact (10 by 42
/// bits). Then y_hi − k ln2_hi/128 is exact too (for |n| < 2^17): for |n| ≥ 1/4 both are
/// multiples of 2^−43 and their difference is below 2^10 in size (|y_lo| ≤ 2^−9 |n hi| +
/// 0.0041 |n|); for smaller n y_hi's finer multiples still hold the difference, and for
/// |n| < 2^−19, |y| < ln2/256 and k = 0.
#[inline(always)]
fn times(n: f64, (n_hi, n_lo): (f64, f64), (hi, lo): (f64, f64)) -> (f64, f64) {
    (n_hi * hi, n_lo * hi + n * lo)
}

/// r = y_hi + y_lo − k ln2/128.
#[inline(always)]
fn rest(y_hi: f64, y_lo: f64, k: f64) -> f64 {
    (y_hi - k * STEP_HI) + (y_lo - k * STEP_LO)
}

/// 1 − e^(−x) of four values x ≥ 0 (the Janosi factor at |j|/K), with the exponent of
/// [`powf4`]: within about 2.5e-16 (1 + x) of libm's `exp` in e^(−x). Above 700 it takes
/// e^−700 (1 − e^(−x) is 1 there to the last bit); NaN stays NaN. Four independent lanes: a
/// libm `exp` call per node costs about 85 instructions, and the series taken one node at a
/// time waits on its own chain of operations (the single wheel ran 7 % slower that way).
/// Here y = −x is exact and so is y − k ln2_hi/128 (Sterbenz: for k ≠ 0 the two are within a
/// factor of 2).
#[inline(always)]
pub fn one_minus_exp_neg4(x: [f64; 4]) -> [f64; 4] {
    // (a comparison, not `min`: min would turn a NaN into 700)
    let y = x.map(|x| if x > Y_MAX { -Y_MAX } else { -x });
    let tk = y.map(reduce);
    let rows = tk.map(|(t, _)| exp_row(t));
    let mut r = [0.0; 4];
    for l in 0..4 {
        let (t, k) = tk[l];
        r[l] = 1.0 - exp_reduced(t, (y[l] - k * STEP_HI) - k * STEP_LO, rows[l]);
    }
    r
}

/// Whether z^n takes the fast path.
#[inline(always)]
fn fast(z: f64, y: f64) -> bool {
    z.is_normal() && z > 0.0 && y.abs() < Y_MAX
}

/// z^n of four values (see the module). The lanes outside the fast path are looked for once
/// the four results are computed, behind one test for the four: with only a test per lane
/// the compiler computed e^y lane by lane inside it (a stand-alone copy of the SCM's loop ran
/// 402 instead of 247 instructions per four lanes).
#[inline(always)]
pub fn powf4(z: [f64; 4], n: f64) -> [f64; 4] {
    let ns = split(n);
    let ln_rows = z.map(ln_row);
    let (mut yh, mut yl, mut y, mut tk) = ([0.0; 4], [0.0; 4], [0.0; 4], [(0.0, 0.0); 4]);
    for l in 0..4 {
        (yh[l], yl[l]) = times(n, ns, ln(z[l], ln_rows[l]));
        y[l] = yh[l] + yl[l];
        tk[l] = reduce(y[l]);
    }
    let exp_rows = tk.map(|(t, _)| exp_row(t));
    let mut r = [0.0; 4];
    for l in 0..4 {
        let (t, k) = tk[l];
        r[l] = exp_reduced(t, rest(yh[l], yl[l], k), exp_rows[l]);
    }
    let mut slow = false;
    for l in 0..4 {
        slow |= !fast(z[l], y[l]);
    }
    if slow {
        for l in 0..4 {
            if !fast(z[l], y[l]) {
                r[l] = z[l].powf(n);
            }
        }
    }
    r
}

/// z^n of one value, the same bits as a lane of [`powf4`].
#[inline(always)]
pub fn powf1(z: f64, n: f64) -> f64 {
    let (y_hi, y_lo) = times(n, split(n), ln(z, ln_row(z)));
    let y = y_hi + y_lo;
    let (t, k) = reduce(y);
    if fast(z, y) {
        exp_reduced(t, rest(y_hi, y_lo, k), exp_row(t))
    } else {
        z.powf(n)
    }
}

/// [ln c_i as a multiple of 2^−32, ln c_i − that], c_i = 1 + (i + ½)/128 (mpmath at 200 bits:
/// the first rounded to 2^−32, the second to the nearest f64).
const LN_C: [[f64; 2]; 128] = [
    [0.0038986403960734606, 1.9583862435018887e-11],
    [0.011650617234408855, -1.443358130264098e-11],
    [0.019342962885275483, -4.2144548495503157e-11],
    [0.02697658771649003, -1.8287954540626996e-11],
    [0.03455238160677254, -1.0011280859244539e-10],
    [0.04207121394574642, -2.505936743876104e-11],
    [0.049533935030922294, 9.13543372190713e-11],
    [0.056941376300528646, 9.96097792435712e-11],
    [0.06429435079917312, -9.37758594677315e-11],
    [0.0715936531778425, 9.166320099982714e-12],
    [0.07884006178937852, -8.160249929505854e-11],
    [0.08603433729149401, 5.030914150283054e-11],
    [0.09317722474224865, 1.119346354032418e-10],
    [0.10026945313438773, 2.928741775600615e-11],
    [0.1073117358610034, -7.191534822808864e-11],
    [0.11430477118119597, 9.886265928428356e-11],
    [0.1212492436170578, 1.5811884868243513e-11],
    [0.12814582278952003, -9.758998707918601e-11],
    [0.13499516458250582, -4.500099157971837e-11],
    [0.14179791184142232, 1.883503046672129e-11],
    [0.1485546943731606, -5.002345775240913e-11],
    [0.1552661289460957, -3.497175350996533e-11],
    [0.1619328202214092, 4.790405161832901e-11],
    [0.16855536098591983, 4.388683375829796e-11],
    [0.17513433215208352, -2.4234368106619178e-11],
    [0.18167030322365463, -1.160199495393822e-10],
    [0.18816383252851665, -1.1033366337389955e-10],
    [0.19461546768434346, 1.532820163615373e-11],
    [0.2010257460642606, -3.669860656467151e-12],
    [0.20739519433118403, 1.4886557579582982e-11],
    [0.21372432936914265, 2.8575487303982835e-11],
    [0.22001365828327835, 2.2003749845652096e-11],
    [0.2262636786326766, 1.7776787951874974e-11],
    [0.23247487866319716, 7.98969051535542e-11],
    [0.2386477377731353, 7.703970546616037e-11],
    [0.24478272651322186, -9.553094349724108e-11],
    [0.25088030635379255, -6.798313159118002e-11],
    [0.2569409308489412, 4.8559218514692e-11],
    [0.26296504540368915, 9.719220577885905e-11],
    [0.26895308727398515, 7.151881145677807e-11],
    [0.2749054857995361, 7.32631401963675e-11],
    [0.28082266286946833, 3.1419453302544664e-11],
    [0.2867050326894969, 1.144574398439858e-10],
    [0.29255300271324813, -2.6870693681161533e-11],
    [0.2983669724781066, 7.369066353734916e-11],
    [0.3041473354678601, -5.633856376835432e-13],
    [0.30989447771571577, 7.148921908560586e-12],
    [0.3156087789684534, 1.7849927613768523e-11],
    [0.3212906124535948, 1.3948824774351661e-13],
    [0.32694034511223435, -1.1638103342680815e-10],
    [0.33255833736620843, -6.61318326926438e-11],
    [0.338144944049418, -4.070157485446135e-11],
    [0.34370051394216716, -8.884871821500474e-11],
    [0.34922538977116346, 1.4124840588746124e-11],
    [0.3547199091408402, -3.791114441262794e-11],
    [0.36018440360203385, -2.7026057249308822e-11],
    [0.3656191995833069, -2.2342197288086036e-11],
    [0.37102461815811694, -3.0244272771689874e-11],
    [0.3764009752776474, -1.133943100626082e-10],
    [0.38174858153797686, -4.712852114039477e-11],
    [0.38706774287857115, 8.987713521182975e-11],
    [0.39235876058228314, 2.0580733250558812e-11],
    [0.3976219305768609, 7.027758441122556e-11],
    [0.40285754459910095, 1.0198256727513165e-10],
    [0.4080658897291869, 7.903485592073823e-11],
    [0.41324724862352014, -7.330080495404059e-11],
    [0.41840189904905856, 8.982526095406161e-11],
    [0.423530115513131, -7.327726734877628e-12],
    [0.42863216740079224, -1.1093480889684305e-11],
    [0.4337083203718066, 4.975277188433423e-11],
    [0.43875883612781763, 7.981030697775279e-11],
    [0.4437839724123478, -2.0468124073331217e-12],
    [0.44878398277796805, 4.903866146344467e-11],
    [0.4537591175176203, -5.049981844370618e-11],
    [0.45870962273329496, -1.0631829899278662e-10],
    [0.46363574103452265, -7.149013953385532e-11],
    [0.4685377115383744, 2.4864846394952348e-11],
    [0.4734157701022923, -8.562016789805149e-11],
    [0.4782701483927667, 8.87035662874768e-11],
    [0.48310107574798167, 3.154155219758862e-12],
    [0.4879087773151696, 4.069400415972989e-12],
    [0.4926934754475951, -5.0198637812414095e-12],
    [0.497455389238894, -3.607504349743176e-11],
    [0.5021947345230728, 4.364265549032001e-11],
    [0.5069117243401706, 1.0468373224124807e-10],
    [0.5116065687034279, 4.563416771413634e-11],
    [0.5162794743664563, 8.199822595492377e-11],
    [0.5209306455217302, 1.0245512785475612e-10],
    [0.5255602835677564, -4.4829043031024545e-11],
    [0.5301685866434127, -3.429109139472539e-11],
    [0.5347557505592704, 5.675729355043306e-11],
    [0.5393219685647637, 3.084520945607537e-11],
    [0.5438674308825284, 8.47550934003385e-11],
    [0.5483923256397247, -7.415156869716222e-11],
    [0.5528968377038836, -1.720591033798327e-11],
    [0.5573811500798911, 5.4115271425121715e-11],
    [0.5618454432114959, 5.119594160340896e-11],
    [0.5662898949813098, 4.180610105306922e-11],
    [0.5707146809436381, 5.983345853465484e-11],
    [0.5751199745573103, -8.592240236695374e-11],
    [0.5795059464871883, -7.254611537812403e-11],
    [0.5838727655354887, 4.549395438885623e-11],
    [0.5882205984089524, 1.0813368765004156e-10],
    [0.5925496097188443, -1.1217269580604446e-10],
    [0.5968599610496312, 5.816259860360831e-11],
    [0.601151813287288, -9.795311432407275e-11],
    [0.6054253240581602, -9.144329637633604e-11],
    [0.6096806495916098, -5.4754562142861325e-11],
    [0.613917944021523, -9.152506612885333e-12],
    [0.6181373596191406, -6.406189112731087e-11],
    [0.6223390463273972, 8.138151430981016e-11],
    [0.6265231529250741, 6.278659284436094e-12],
    [0.6306898256298155, -3.6167541676776675e-12],
    [0.6348392092622817, -8.927144429576495e-11],
    [0.6389714465476573, -8.973652997840824e-11],
    [0.6430866785813123, 2.1715016617334622e-11],
    [0.647185045061633, -6.632344071477653e-11],
    [0.6512666833586991, -4.3740979931913716e-11],
    [0.6553317296784371, -1.1530948166695218e-10],
    [0.6593803181312978, -4.217000065163136e-11],
    [0.6634125816635787, -4.6512497606052626e-11],
    [0.6674286513589323, -8.697606675137424e-11],
    [0.6714286566711962, -6.58938989881588e-11],
    [0.6754127256572247, -3.7047924070463045e-11],
    [0.6793809847440571, 5.174029085907573e-11],
    [0.6833335591945797, -8.29590323327682e-11],
    [0.6872705721762031, -1.0524286417871333e-10],
    [0.6911921456921846, 3.195739140812758e-11],
];

/// [2^(j/128) to the nearest f64, 2^(j/128) − that to the nearest f64] (mpmath at 200 bits).
const EXP2: [[f64; 2]; 128] = [
    [1.0, 0.0],
    [1.0054299011128027, 9.499186535455032e-17],
    [1.0108892860517005, -1.5234778603368577e-17],
    [1.016378314910953, -5.77217007319966e-17],
    [1.0218971486541166, 5.109225028973444e-17],
    [1.0274459491187637, -4.9560741746453704e-17],
    [1.0330248790212284, 7.600838874027088e-18],
    [1.0386341019613787, 5.996273788852511e-17],
    [1.0442737824274138, 8.551889705537965e-17],
    [1.0499440858006872, 5.592937848127003e-17],
    [1.0556451783605572, 1.759325738772092e-18],
    [1.061377227289262, -1.1973537085365658e-17],
    [1.0671404006768237, -7.899853966841582e-17],
    [1.0729348675259756, -3.839668843358824e-18],
    [1.0787607977571199, -6.656660436056593e-17],
    [1.0846183622133092, 3.166152845816346e-17],
    [1.0905077326652577, -3.046782079812471e-17],
    [1.0964290818163769, -5.919933484449316e-17],
    [1.102382583307841, 5.2660368715706944e-17],
    [1.1083684117236787, -8.786813845180527e-17],
    [1.1143867425958924, 1.0410278456845571e-16],
    [1.1204377524096067, -6.201085906554179e-17],
    [1.1265216186082418, 5.165856758795457e-17],
    [1.1326385195987192, 3.237356166738e-17],
    [1.1387886347566916, 8.912812676025408e-17],
    [1.1449721444318042, 4.6412898921700107e-17],
    [1.1511892299529827, 3.250710218863827e-17],
    [1.1574400736337511, -9.1238712311344e-17],
    [1.1637248587775775, 3.8292048369240935e-17],
    [1.1700437696832502, -1.8477442017900047e-18],
    [1.1763969916502812, 5.554203254218079e-17],
    [1.182784710984341, 1.542975430079076e-17],
    [1.189207115002721, 3.982015231465646e-17],
    [1.1956643920398273, 4.6166036704814814e-17],
    [1.202156731452703, 6.644981499252301e-17],
    [1.2086843236265816, -4.746725945228984e-17],
    [1.215247359980469, -7.712630692681488e-17],
    [1.2218460329727576, -1.0611021211402691e-16],
    [1.22848053610687, -1.89878163130253e-17],
    [1.2351510639369334, -1.0755244344307841e-16],
    [1.241857812073484, 4.658027591836937e-17],
    [1.2486009771892048, -8.261810999021964e-17],
    [1.255380757024691, -6.7113898212968784e-18],
    [1.2621973503942507, -3.0844648874738465e-17],
    [1.2690509571917332, 2.667932131342186e-18],
    [1.275941778396392, 9.91543024421429e-17],
    [1.2828700160787783, 1.713594918243561e-17],
    [1.2898358734066657, 8.949257530897592e-17],
    [1.2968395546510096, 2.5382502794888315e-17],
    [1.3038812651919358, 8.647675598267871e-17],
    [1.3109612115247644, -7.181536135519454e-17],
    [1.318079601266064, -5.4579558271491535e-17],
    [1.3252366431597413, -2.8587312100388614e-17],
    [1.3324325470831615, -5.101586630916744e-17],
    [1.339667524053303, 8.927282594831732e-17],
    [1.3469417862329458, 3.224065101254679e-17],
    [1.3542555469368927, 7.70094837980299e-17],
    [1.3616090206382248, 1.533787661270668e-18],
    [1.3690024229745905, 9.593797919118849e-17],
    [1.3764359707545302, -6.898588935871801e-17],
    [1.383909881963832, -6.770511658794786e-17],
    [1.3914243757719262, -4.9061748652889893e-17],
    [1.3989796725383112, -9.614213209051323e-17],
    [1.4065759938190154, 7.034914812136422e-18],
    [SQRT_2, -9.667293313452913e-17],
    [1.4218926021691656, -1.6077828915890244e-17],
    [1.42961333839197, -1.2031642489053655e-17],
    [1.4373759974489824, -4.2040340164675566e-17],
    [1.4451808069770467, -3.0237581349939873e-17],
    [1.4530279958490526, -5.779948609396106e-17],
    [1.460917794180647, -5.600377186075216e-17],
    [1.4688504333369818, 8.465882756533628e-17],
    [1.4768261459394993, -3.483994556892796e-17],
    [1.4848451658727524, 1.0780086764407481e-16],
    [1.4929077282912648, 1.4192920154284036e-17],
    [1.5010140696264256, -6.413767275790235e-17],
    [1.5091644275934228, -1.016455327754295e-16],
    [1.5173590411982147, -4.308699472043341e-17],
    [1.5255981507445384, -1.1024941712342561e-16],
    [1.533881997840956, 8.875226844438446e-17],
    [1.5422108254079407, 7.949834809697621e-17],
    [1.550584877685, -1.4600706590689385e-17],
    [1.559004400237837, 3.7812070533575275e-17],
    [1.567469639965553, -1.0352061768849722e-16],
    [1.5759808451078865, -1.0136916471278304e-17],
    [1.5845382652524937, -1.9337717034585703e-17],
    [1.593142151342267, -1.0094406542311964e-16],
    [1.6017927556826934, -6.054917453527784e-17],
    [1.6104903319492543, 2.4707192569797888e-17],
    [1.6192351351948637, 2.0941334154229092e-17],
    [1.6280274218573478, -6.712955084707084e-17],
    [1.6368674497669644, 7.698325071319876e-17],
    [1.645755478153965, -1.0125679913674773e-16],
    [1.6546917676561943, 9.643294303196029e-17],
    [1.6636765803267364, 5.8909926967131e-17],
    [1.6727101796415966, -5.476715964599563e-17],
    [1.681792830507429, 8.199010020581497e-17],
    [1.6909247992693053, -9.66967147439488e-17],
    [1.7001063537185235, -8.0237193703977e-18],
    [1.709337763100463, -9.868779456632931e-17],
    [1.718619298122478, -1.851380418263111e-17],
    [1.7279512309618377, -1.0750981861204642e-16],
    [1.7373338352737062, 3.164389299292957e-17],
    [1.746767386199169, -1.0752290483507515e-16],
    [1.7562521603732995, 2.960140695448873e-17],
    [1.7657884359332727, 9.461315018083268e-17],
    [1.7753764925265212, 6.429731796556572e-17],
    [1.785016611318935, 1.5330400121031314e-17],
    [1.7947090750031072, 1.8227458427912087e-17],
    [1.804454167806624, -5.177222408793318e-17],
    [1.8142521755003989, -9.969531538920349e-17],
    [1.8241033854070534, -1.0159627862277083e-16],
    [1.8340080864093424, 3.283107224245627e-17],
    [1.843966568958626, -5.939742026949965e-17],
    [1.8539791250833855, 9.761887490727594e-17],
    [1.864046048397789, 6.540912680620572e-17],
    [1.8741676341103, -6.122763413004143e-17],
    [1.8843441790323345, -8.226593125533711e-17],
    [1.8945759815869656, 3.4034035352165297e-17],
    [1.9048633418176741, 6.533857514718279e-17],
    [1.9152065613971474, -1.0619946056195963e-16],
    [1.925605943636125, -9.914963769693741e-17],
    [1.9360617934922943, 1.0332385960676326e-16],
    [1.9465744175792332, 6.811022349533877e-17],
    [1.9571441241754002, 8.960767791036668e-17],
    [1.9677712232331759, -1.0314928011531132e-16],
    [1.978456026387951, 4.0388753109278167e-17],
    [1.9891988469672663, 8.2051326383692e-18],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_and_one_agree_with_libm_pow_to_a_few_ulp_per_unit_of_exponent() {
        let mut worst: f64 = 0.0;
        let mut cases = 0;
        // Bekker's n (0.3–2.5), n + 1 and 1/n (the loose layer's work), the γ field's
        // sharpening q (1–11) and its kernel's exponent −f (−5 to 0)
        let exponents = [
            0.3, 0.5, 0.8, 1.0, 1.1, 1.11, 1.3, 1.7, 2.0, 2.5, 3.3, 3.5, 5.0, 11.0, 0.0, -0.0,
            -0.01, -0.5, -1.0, -2.2, -5.0,
        ];
        for &n in &exponents {
            // z over fourteen decades (the γ kernel takes squared node distances up to about
            // 1e5), log-spaced with an irrational step (no lattice of powers of two), four at
            // a time
            let mut z = 1e-9_f64;
            while z < 1e5 {
                let zs = [z, z * 1.000_1, z * 1.37, z * 2.0];
                let got = powf4(zs, n);
                for l in 0..4 {
                    let want = zs[l].powf(n);
                    let rel = ((got[l] - want) / want).abs();
                    let bound = 2.5e-16 * (1.0 + (n * zs[l].ln()).abs());
                    worst = worst.max(rel / bound);
                    assert!(
                        rel <= bound,
                        "{}^{n}: {:e} against libm {want:e} (relative {rel:e}, bound {bound:e})",
                        zs[l],
                        got[l]
                    );
                    assert_eq!(got[l].to_bits(), powf1(zs[l], n).to_bits(), "lane {l}");
                    cases += 1;
                }
                z *= 1.013_7;
            }
        }
        // edge lanes: zero, subnormal, infinity and NaN go to libm
        let edge = powf4([0.0, 1e-310, f64::INFINITY, 1.0], 1.1);
        assert_eq!(edge[0], 0.0);
        assert_eq!(edge[1], 1e-310_f64.powf(1.1));
        assert_eq!(edge[2], f64::INFINITY);
        assert_eq!(edge[3], 1.0);
        assert!(powf1(f64::NAN, 1.1).is_nan());
        println!("{cases} cases, worst relative error {worst:.2} of the bound");
    }

    #[test]
    fn the_janosi_factor_agrees_with_libm_four_lanes_at_a_time() {
        let (mut worst, mut cases): (f64, usize) = (0.0, 0);
        // |j|/K from 1e−12 to 700, log-spaced with an irrational step, four at a time
        let mut x = 1e-12_f64;
        while x < 700.0 {
            let xs = [x, x * 1.000_3, x * 1.41, x * 2.9];
            let got = one_minus_exp_neg4(xs);
            for l in 0..4 {
                // compared as e^(−x): 1 − e^(−x) itself carries the same absolute error
                let (e, want) = (1.0 - got[l], (-xs[l]).exp());
                let err = (e - want).abs();
                let bound = 2.5e-16 * (1.0 + xs[l]) * want + 1.2e-16;
                worst = worst.max(err / bound);
                assert!(err <= bound, "e^−{:e}: {e:e} against libm {want:e}", xs[l]);
                cases += 1;
            }
            x *= 1.009_1;
        }
        let edge = one_minus_exp_neg4([0.0, 1e6, f64::INFINITY, f64::NAN]);
        assert_eq!(edge[0], 0.0);
        assert_eq!(edge[1], 1.0);
        assert_eq!(edge[2], 1.0);
        assert!(edge[3].is_nan());
        println!("{cases} cases, worst error {worst:.2} of the bound");
    }

    /// Every lane of z^n and of the Janosi factor for a spread of inputs, as bits.
    #[inline(always)]
    fn all_bits() -> Vec<u64> {
        let mut out = Vec::new();
        let mut z = 1e-9_f64;
        while z < 10.0 {
            let zs = [z, z * 1.37, z * 2.0, z * 3.1];
            for n in [0.3, 1.1, 2.5] {
                out.extend(powf4(zs, n).map(f64::to_bits));
            }
            out.extend(one_minus_exp_neg4(zs.map(|z| z * 70.0)).map(f64::to_bits));
            z *= 1.05;
        }
        out
    }

    #[test]
    fn the_avx2_code_gives_the_same_bits() {
        let plain = all_bits();
        let (avx2, had) = crate::contact::scm::simd::with_avx2(
            #[inline(always)]
            |avx2| (all_bits(), avx2),
        );
        assert_eq!(plain, avx2);
        println!(
            "{} values, AVX2 {}",
            plain.len(),
            if had { "on" } else { "not available" }
        );
    }

    /// a · b exactly as hi + lo (Dekker's product with Veltkamp's split, plain arithmetic)
    fn two_product(a: f64, b: f64) -> (f64, f64) {
        let split = |x: f64| {
            let t = 134_217_729.0 * x; // 2^27 + 1
            let hi = t - (t - x);
            (hi, x - hi)
        };
        let (p, (ah, al), (bh, bl)) = (a * b, split(a), split(b));
        (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
    }

    #[test]
    fn the_tables_agree_with_libm_and_with_themselves() {
        let ulp = |x: f64| f64::from_bits(x.abs().to_bits() + 1) - x.abs();
        // ln c_i: the large part a multiple of 2^−32 within 2^−33 of libm's ln c_i, the rest
        // below 2^−33, the sum within libm's own error (1 ulp) of it
        for (i, &[hi, lo]) in LN_C.iter().enumerate() {
            let c = 1.0 + (i as f64 + 0.5) / 128.0;
            let want = c.ln();
            assert_eq!((hi * 4_294_967_296.0).fract(), 0.0, "row {i}");
            assert!((hi - want).abs() <= 2f64.powi(-33) + ulp(want), "row {i}");
            assert!(lo.abs() <= 2f64.powi(-33), "row {i}");
            // (hi − want is exact: both within a factor of 2)
            assert!(
                ((hi - want) + lo).abs() <= ulp(want),
                "row {i}: {hi} + {lo:e} against {want}"
            );
        }
        // 2^(j/128): the large part libm's exp2 to 1 ulp, the rest below half its ulp, the
        // sum within 1 ulp of libm
        for (j, &[hi, lo]) in EXP2.iter().enumerate() {
            let want = (j as f64 / 128.0).exp2();
            assert!((hi - want).abs() <= ulp(want), "row {j}");
            assert!(lo.abs() <= 0.5 * ulp(hi), "row {j}");
            assert!(((hi - want) + lo).abs() <= ulp(want), "row {j}");
        }
        // and beyond libm's precision: 2^(a/128) 2^(b/128) = 2^((a + b)/128) in double-double
        // arithmetic, to 2^−102 relative (each row is right to about 2^−106)
        let mut worst: f64 = 0.0;
        for (a, &[ah, al]) in EXP2.iter().enumerate() {
            for (b, &[bh, bl]) in EXP2.iter().enumerate() {
                let (p, e) = two_product(ah, bh);
                let rest = e + (ah * bl + al * bh);
                let (twice, [ch, cl]) = if a + b < 128 {
                    (1.0, EXP2[a + b])
                } else {
                    (2.0, EXP2[a + b - 128])
                };
                // (p − twice · ch is exact: both within a factor of 2)
                let diff = ((p - twice * ch) + (rest - twice * cl)) / p;
                worst = worst.max(diff.abs());
                assert!(diff.abs() <= 2f64.powi(-102), "rows {a} and {b}: {diff:e}");
            }
        }
        println!("2^(j/128) table: worst product mismatch {worst:.1e} relative");
    }
}
