//! Normal stress: the pressure distribution γ (DESIGN.md §6.4) and the elastic–plastic
//! pressure law (§6.5).
//!
//! **γ.** The seed's R_i = Σ_{j≠i} 1/(|r_j − r_i|²)^f(tan φ / c) has units in its exponent's
//! argument; here f = f_c (1 − χ) with the dimensionless friction share
//! χ = p̄ tan φ / (c + p̄ tan φ), and a physical length ℓ = ratio · b_eff regularises the
//! kernel: R_i = Σ_{j≠i} (|r_j − r_i|² + ℓ²)^(−f), and γ_i = c_i^q / mean(c^q) with the
//! centrality c_i = R_i / max R (mean exactly 1).
//!
//! **Why the power q** (a deviation from DESIGN.md §6.4, which has γ = R / mean R): a sum of a
//! positive, decreasing kernel cannot peak much above the patch mean — over every f > 0 and
//! ℓ from 0 to 2 b_eff the largest γ of a square patch is 1.2–1.4 (computed in the tests),
//! while the seed asks about 2 for cohesion-dominated soil. Sharpening the centrality by
//! q = 1 + q_c (1 − χ) keeps the seed's shape and its limits (χ → 1: f → 0, q → 1, flat)
//! and reaches the seed's peak: q_c = 2.4 (`scm.gamma_sharpening`) with f_c = 1 and
//! ℓ = b_eff/4 gives max γ = 2.0 on a 20 × 20 cohesive patch.
//!
//! Cost: the kernel sum is evaluated between blocks of B × B nodes (weighted by their contact
//! counts, at the block centres), with B the smallest size keeping at most [`MAX_BLOCKS`]
//! occupied blocks and B ≤ ℓ / h (so the kernel changes little across a block); the nodes
//! interpolate bilinearly between block centres. The kernel comes from a table of block offsets, so a patch of
//! ≈ 400 nodes costs about 10⁴ multiply–adds and a few hundred powers. B = 1 is the exact
//! node sum, taken row by row: a row's patch nodes form runs of consecutive columns, and
//! the kernel over a run is a difference of prefix sums of the kernel row (nodes × runs
//! instead of nodes² terms; the same sum to round-off). The blocked sum's error against it
//! is measured in the tests.

use super::patch::Patch;
use super::powf::powf1;
use super::raster::Window;

/// Most blocks in the γ kernel sum (cost ∝ blocks²).
pub const MAX_BLOCKS: usize = 144;

/// Scratch for γ.
#[derive(Debug, Clone, Default)]
pub struct GammaScratch {
    count: Vec<f64>,
    occ: Vec<(u32, u32, f64)>,
    acc: Vec<f64>,
    r: Vec<f64>,
    table: Vec<f64>,
    /// Exact sum (B = 1): runs of consecutive patch nodes per row (row, first, last column),
    /// and prefix sums of each kernel row.
    runs: Vec<(u32, u32, u32)>,
    prefix: Vec<f64>,
    /// Per run: the start of its kernel row in `prefix` from the current node row.
    offsets: Vec<usize>,
}

/// The dimensionless friction share χ = p̄ tan φ / (c + p̄ tan φ).
pub fn friction_share(p_mean: f64, tan_phi: f64, cohesion: f64) -> f64 {
    let fr = p_mean.max(0.0) * tan_phi;
    if fr + cohesion > 0.0 {
        fr / (fr + cohesion)
    } else {
        1.0
    }
}

/// γ exponent f = f_c (1 − χ) for a patch of mean pressure `p_mean`.
pub fn gamma_exponent(f_c: f64, p_mean: f64, tan_phi: f64, cohesion: f64) -> f64 {
    f_c * (1.0 - friction_share(p_mean, tan_phi, cohesion))
}

/// γ sharpening q = 1 + q_c (1 − χ).
pub fn gamma_sharpening(q_c: f64, p_mean: f64, tan_phi: f64, cohesion: f64) -> f64 {
    1.0 + q_c * (1.0 - friction_share(p_mean, tan_phi, cohesion))
}

/// Fill `gamma` (dense over `win`) for the contact nodes of patch `p` (label == p).
/// Nodes of other patches are not touched.
#[allow(clippy::too_many_arguments)]
pub fn gamma_patch(
    win: &Window,
    h: f64,
    label: &[u32],
    p: u32,
    patch: &Patch,
    f: f64,
    ell: f64,
    q: f64,
    gamma: &mut [f64],
    s: &mut GammaScratch,
) {
    let n = patch.nodes;
    let (ni, nj) = (win.ni, win.nj);
    if n < 3 || f <= 0.0 {
        for k in 0..win.len() {
            if label[k] == p {
                gamma[k] = 1.0;
            }
        }
        return;
    }
    // block size: as small as the budget allows, never coarser than ℓ
    let mut b = 1usize;
    while n as f64 / (b * b) as f64 > MAX_BLOCKS as f64 && ((b + 1) as f64) <= (ell / h).max(1.0) {
        b += 1;
    }
    let (bi, bj) = (ni.div_ceil(b), nj.div_ceil(b));
    let nb = bi * bj;
    s.count.clear();
    s.count.resize(nb, 0.0);
    for (lj, row) in label.chunks_exact(ni).take(nj).enumerate() {
        let block_row = (lj / b) * bi;
        for (li, &l) in row.iter().enumerate() {
            if l == p {
                s.count[block_row + if b == 1 { li } else { li / b }] += 1.0;
            }
        }
    }
    // occupied blocks as (block i, block j, count), and their bounding box
    s.occ.clear();
    let (mut wi, mut wj) = (0usize, 0usize);
    let (mut mi, mut mj) = (usize::MAX, usize::MAX);
    for qj in 0..bj {
        for qi in 0..bi {
            let q = qj * bi + qi;
            if s.count[q] > 0.0 {
                s.occ.push((qi as u32, qj as u32, s.count[q]));
                mi = mi.min(qi);
                mj = mj.min(qj);
                wi = wi.max(qi);
                wj = wj.max(qj);
            }
        }
    }
    let (tw, th) = (wi - mi + 1, wj - mj + 1);
    // kernel between block centres by |offset| (node units): a quadrant table, so the pair
    // sum costs one multiply–add per pair
    let ell_n2 = (ell / h).powi(2);
    s.table.clear();
    s.table.resize(tw * th, 0.0);
    for oj in 0..th {
        for oi in 0..tw {
            // symmetric in the two offsets ((a + b) + c = (b + a) + c exactly): the mirror
            // entry, in an earlier row, is reused
            s.table[oj * tw + oi] = if oi < oj && oj < tw {
                s.table[oi * tw + oj]
            } else {
                let (dx, dy) = ((oi * b) as f64, (oj * b) as f64);
                powf1(dx * dx + dy * dy + ell_n2, -f)
            };
        }
    }
    // a block's own nodes, seen from one of them: mean squared spacing of a b × b square,
    // (b² − 1)/6 per axis, one node excluded (j ≠ i)
    let self_kernel = powf1(((b * b) as f64 - 1.0) / 3.0 + ell_n2, -f);
    s.r.clear();
    s.r.resize(nb, 0.0);
    let mut sum = 0.0;
    if b == 1 {
        // the exact node sum (j ≠ i) by rows: the patch's nodes in a row form runs of
        // consecutive columns, and the kernel summed over a run is a difference of the
        // kernel row's prefix sums (the kernel is positive, so these are monotone and the
        // differences carry round-off of the sum's own size)
        s.runs.clear();
        for &(qi, qj, _) in &s.occ {
            match s.runs.last_mut() {
                Some(r) if r.0 == qj && r.2 + 1 == qi => r.2 = qi,
                _ => s.runs.push((qj, qi, qi)),
            }
        }
        let pw = tw + 1;
        s.prefix.clear();
        s.prefix.resize(pw * th, 0.0);
        for oj in 0..th {
            let mut acc = 0.0;
            for d in 0..tw {
                acc += s.table[oj * tw + d];
                s.prefix[oj * pw + d + 1] = acc;
            }
        }
        s.acc.clear();
        // per run, where its kernel row starts in `prefix` as seen from the current node's
        // row (the occupied blocks come row by row: set again when the row changes), so a
        // node–run pair reads its two or four prefix entries directly
        let mut offsets_row = u32::MAX;
        for &(ai, aj, _) in &s.occ {
            if aj != offsets_row {
                offsets_row = aj;
                s.offsets.clear();
                s.offsets.extend(
                    s.runs
                        .iter()
                        .map(|&(cj, _, _)| aj.abs_diff(cj) as usize * pw),
                );
            }
            let mut r = 0.0;
            for (&(cj, c0, c1), &off) in s.runs.iter().zip(&s.offsets) {
                let at = |d: u32| s.prefix[off + d as usize];
                // Σ of the kernel row over column offsets lo..=hi
                let sum = |lo: u32, hi: u32| at(hi + 1) - at(lo);
                r += if c1 < ai {
                    sum(ai - c1, ai - c0)
                } else if c0 > ai {
                    sum(c0 - ai, c1 - ai)
                } else {
                    // the run spans column ai: offsets ai − c0 down to 0 on the left (not 0
                    // in the node's own row: j ≠ i), 1 up to c1 − ai on the right
                    let first = u32::from(cj == aj);
                    (at(ai - c0 + 1) - at(first)) + (at(c1 - ai + 1) - at(1))
                };
            }
            s.acc.push(r);
        }
        for (a, &(qi, qj, _)) in s.occ.iter().enumerate() {
            s.r[qj as usize * bi + qi as usize] = s.acc[a];
        }
        let r_max = s.acc.iter().cloned().fold(0.0, f64::max);
        for (lj, row) in label.chunks_exact(ni).take(nj).enumerate() {
            for (li, &l) in row.iter().enumerate() {
                if l == p {
                    let k = lj * ni + li;
                    let c = s.r[lj * bi + li] / r_max;
                    let v = if q == 1.0 { c } else { powf1(c, q) };
                    gamma[k] = v;
                    sum += v;
                }
            }
        }
    } else {
        // the field at every block centre of the bounding box (empty blocks included, so the
        // nodes can interpolate bilinearly between centres); a block's own nodes enter at
        // their mean spacing
        for qj in mj..=wj {
            for qi in mi..=wi {
                let q = qj * bi + qi;
                let mut r = s.count[q] * self_kernel;
                for &(oi, oj, oc) in &s.occ {
                    let (oi, oj) = (oi as usize, oj as usize);
                    if oi == qi && oj == qj {
                        continue;
                    }
                    r += oc * s.table[oj.abs_diff(qj) * tw + oi.abs_diff(qi)];
                }
                s.r[q] = r;
            }
        }
        let r_max = (mj..=wj)
            .flat_map(|qj| (mi..=wi).map(move |qi| (qi, qj)))
            .map(|(qi, qj)| s.r[qj * bi + qi])
            .fold(0.0, f64::max);
        let half = (b as f64 - 1.0) / 2.0;
        for (k, li, lj) in (0..nj).flat_map(|lj| (0..ni).map(move |li| (lj * ni + li, li, lj))) {
            if label[k] != p {
                continue;
            }
            // block coordinates of the node (block centres at integers)
            let u = ((li as f64 - half) / b as f64).clamp(mi as f64, wi as f64);
            let v = ((lj as f64 - half) / b as f64).clamp(mj as f64, wj as f64);
            let (u0, v0) = (u.floor() as usize, v.floor() as usize);
            let (u1, v1) = ((u0 + 1).min(wi), (v0 + 1).min(wj));
            let (fu, fv) = (u - u0 as f64, v - v0 as f64);
            let rv = |qi: usize, qj: usize| s.r[qj * bi + qi];
            let val = (1.0 - fv) * ((1.0 - fu) * rv(u0, v0) + fu * rv(u1, v0))
                + fv * ((1.0 - fu) * rv(u0, v1) + fu * rv(u1, v1));
            let c = val / r_max;
            let g = if q == 1.0 { c } else { powf1(c.max(0.0), q) };
            gamma[k] = g;
            sum += g;
        }
    }
    let mean = sum / n as f64;
    let ok = mean > 0.0 && mean.is_finite();
    for k in 0..win.len() {
        if label[k] == p {
            gamma[k] = if ok { gamma[k] / mean } else { 1.0 };
        }
    }
}

/// The elastic–plastic law at one node (DESIGN.md §6.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureLaw {
    /// Sinkage exponent n.
    pub n: f64,
    /// Unloading stiffness k_e (Pa/m); infinite selects the seed's purely plastic law.
    pub k_e: f64,
    /// Soil damping d_s (Pa·s/m), elastic branch only.
    pub damping: f64,
}

/// The outcome at one node of a column with a loose layer on top ([`PressureLaw::stress_loose`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LooseStress {
    /// Stress, proposed plastic sinkage and yield pressure of the column.
    pub stress: NodeStress,
    /// Proposed loose thickness and its sinkage (m).
    pub loose: f64,
    pub loose_sink: f64,
    /// Loose soil pressed out of the layer (m): z_ref falls by it.
    pub pressed: f64,
    /// The work of pressing it (J/m²): the layer's own law integrated over its crushing,
    /// ∫ min(γ k u^n, σ_y) du from its sinkage so far (see [`PressureLaw::stress_loose`]).
    pub work: f64,
}

/// The outcome at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeStress {
    /// Normal stress (Pa), ≥ 0.
    pub sigma: f64,
    /// Proposed plastic sinkage (m), ≥ the old one.
    pub z_p: f64,
    /// Proposed yield pressure (Pa).
    pub sigma_y: f64,
    /// The node yielded this step.
    pub yielded: bool,
}

/// The part of the loose-layer law that holds at a node (see [`PressureLaw::stress_loose`]).
enum LooseCase {
    Own,
    Layer { pen: f64, sink: f64, p: f64 },
    Joined,
    Through { zb: f64 },
}

impl PressureLaw {
    /// Stress at sinkage `z` (z_ref − z_object) with plastic sinkage `z_p`, Bekker stiffness
    /// γ k (Pa/m^n), and `v_n` the object's velocity along the base normal (up positive).
    pub fn stress(&self, z: f64, z_p: f64, sigma_y: f64, gk: f64, v_n: f64) -> NodeStress {
        self.stress_with(z, powf1(z.max(0.0), self.n), z_p, sigma_y, gk, v_n)
    }

    /// The stress at a node whose top `loose` metres are loose soil (deposited or eroded onto
    /// it, DESIGN.md §6.8) pressed `loose_sink` so far, over soil that has yielded at
    /// `sigma_y` with plastic sinkage `z_p`; `z` and `z_pow_n` as in [`PressureLaw::stress`].
    /// With no loose layer (`loose` = 0) it is [`PressureLaw::stress_with`].
    ///
    /// The loose layer is virgin soil of its own: an object pressing it `pen = z − z_p` below
    /// the surface meets its Bekker pressure γ k (loose_sink + pen)^n, purely plastic (loose
    /// sand hardly springs back), and the pressed soil leaves the layer (`pressed`: the caller
    /// lowers z_ref by it, and the soil flow displaces it like any plastic increment). So the
    /// soil below keeps its own sinkage reference: a deposit pressed back down does not make
    /// it stronger. The layer is done when it is pressed through (the rest of the
    /// penetration meets the soil below under its own law) or once its pressure reaches the
    /// soil below's yield pressure (what is left of it joins that soil, which yields with it
    /// from there on). Without this a deposit on a rut is as stiff as the compacted soil
    /// under it (the unloading stiffness k_e takes it up to that soil's Bekker pressure at
    /// the full depth), and a slipping grouser that throws soil onto the rut and presses it
    /// again raises the soil's Bekker depth at every pass.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn stress_loose(
        &self,
        z: f64,
        z_pow_n: f64,
        z_p: f64,
        sigma_y: f64,
        loose: f64,
        loose_sink: f64,
        gk: f64,
        v_n: f64,
    ) -> LooseStress {
        match self.loose_case(z, z_p, sigma_y, loose, loose_sink, gk) {
            LooseCase::Own => LooseStress {
                stress: self.stress_with(z, z_pow_n, z_p, sigma_y, gk, v_n),
                loose,
                loose_sink,
                pressed: 0.0,
                work: 0.0,
            },
            LooseCase::Layer { pen, sink, p } => LooseStress {
                stress: NodeStress {
                    sigma: p,
                    z_p,
                    sigma_y,
                    yielded: true,
                },
                loose: loose - pen,
                loose_sink: sink,
                pressed: pen,
                work: self.loose_work(gk, loose_sink, pen, sigma_y),
            },
            // as strong as the soil below: the rest of the layer is part of it
            LooseCase::Joined => LooseStress {
                stress: self.stress_with(z, z_pow_n, z_p, sigma_y, gk, v_n),
                loose: 0.0,
                loose_sink: 0.0,
                pressed: 0.0,
                work: 0.0,
            },
            // pressed through: the soil below, its surface `loose` lower, meets the rest. The
            // layer was crushed under its own law, not under the stress of the soil below (a
            // rim edge that first covers a berm node already lies centimetres below its top)
            LooseCase::Through { zb } => LooseStress {
                stress: self.stress_with(zb, powf1(zb.max(0.0), self.n), z_p, sigma_y, gk, v_n),
                loose: 0.0,
                loose_sink: 0.0,
                pressed: loose,
                work: self.loose_work(gk, loose_sink, loose, sigma_y),
            },
        }
    }

    /// Which part of [`PressureLaw::stress_loose`] holds at sinkage `z`: the node's own law
    /// (out of contact, or no layer), the layer pressed `pen` to its sinkage `sink` at its
    /// own pressure `p` (below σ_y), the layer joined to the soil below (its pressure reached
    /// σ_y), or the layer pressed through (the soil below at sinkage `zb`).
    #[inline]
    fn loose_case(
        &self,
        z: f64,
        z_p: f64,
        sigma_y: f64,
        loose: f64,
        loose_sink: f64,
        gk: f64,
    ) -> LooseCase {
        let pen = z - z_p;
        if pen <= 0.0 || loose <= 0.0 {
            return LooseCase::Own;
        }
        if pen < loose {
            let sink = loose_sink + pen;
            let p = (gk * powf1(sink, self.n)).max(0.0);
            return if p < sigma_y {
                LooseCase::Layer { pen, sink, p }
            } else {
                LooseCase::Joined
            };
        }
        LooseCase::Through { zb: z - loose }
    }

    /// The normal stress of [`PressureLaw::stress_loose`] alone, bit for bit, with
    /// `z_pow_n` = z^`n_z` (z itself for n_z = 1) taken only where that stress needs it: a
    /// flexible rim's solver evaluates a node's stress at several trial deflections and
    /// needs neither the layer's work nor the proposed state, whose powers were most of its
    /// cost (five powers a node where one does here).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn loose_sigma(
        &self,
        z: f64,
        n_z: f64,
        z_p: f64,
        sigma_y: f64,
        loose: f64,
        loose_sink: f64,
        gk: f64,
        v_n: f64,
    ) -> f64 {
        // (z ≤ z_p: no stress, whatever the layer, and no power needed to say so)
        if z <= z_p {
            return 0.0;
        }
        match self.loose_case(z, z_p, sigma_y, loose, loose_sink, gk) {
            LooseCase::Own | LooseCase::Joined => {
                let zn = if n_z == 1.0 { z } else { powf1(z, n_z) };
                self.stress_with(z, zn, z_p, sigma_y, gk, v_n).sigma
            }
            LooseCase::Layer { p, .. } => p,
            LooseCase::Through { zb } => {
                self.stress_with(zb, powf1(zb.max(0.0), self.n), z_p, sigma_y, gk, v_n)
                    .sigma
            }
        }
    }

    /// The work per unit area (J/m²) of pressing a loose layer from its sinkage `sink` by
    /// `t` under its own law, p = γ k u^n, up to the yield pressure `sigma_y` of the soil
    /// below (beyond it the layer would join that soil):
    /// ∫ min(γ k u^n, σ_y) du over [sink, sink + t].
    fn loose_work(&self, gk: f64, sink: f64, t: f64, sigma_y: f64) -> f64 {
        if t <= 0.0 || gk <= 0.0 || sigma_y <= 0.0 {
            return 0.0;
        }
        let n1 = self.n + 1.0;
        let (a, b) = (sink.max(0.0), sink.max(0.0) + t);
        // u*: where the layer's pressure reaches σ_y
        let u_cap = powf1(sigma_y / gk, 1.0 / self.n).clamp(a, b);
        gk / n1 * (powf1(u_cap, n1) - powf1(a, n1)) + sigma_y * (b - u_cap)
    }

    /// The stress of a node known to be elastic, without z^n: `Some(σ_e + d_s max(0, −v_n))`
    /// when that lies below `p_lower`, a lower bound of the Bekker yield p_B — then
    /// [`PressureLaw::stress_with`] returns exactly this σ (elastic branch, the `min` with p_B
    /// inactive). `None` when the bound does not decide (or the law is purely plastic).
    /// Requires z > z_p.
    #[inline]
    pub fn elastic_below(&self, z: f64, z_p: f64, v_n: f64, p_lower: f64) -> Option<f64> {
        if !self.k_e.is_finite() {
            return None;
        }
        let sigma_e = self.k_e * (z - z_p);
        let sigma = sigma_e + self.damping * (-v_n).max(0.0);
        (sigma_e < p_lower && sigma < p_lower).then_some(sigma)
    }

    /// [`PressureLaw::stress`] with z^n given.
    pub fn stress_with(
        &self,
        z: f64,
        z_pow_n: f64,
        z_p: f64,
        sigma_y: f64,
        gk: f64,
        v_n: f64,
    ) -> NodeStress {
        if z <= z_p {
            return NodeStress {
                sigma: 0.0,
                z_p,
                sigma_y,
                yielded: false,
            };
        }
        let p_b = (gk * z_pow_n).max(0.0);
        if !self.k_e.is_finite() {
            // purely plastic: the surface follows the object down
            return NodeStress {
                sigma: p_b,
                z_p: z,
                sigma_y: p_b,
                yielded: true,
            };
        }
        let sigma_e = self.k_e * (z - z_p);
        if sigma_e >= p_b {
            NodeStress {
                sigma: p_b,
                z_p: (z - p_b / self.k_e).max(z_p),
                sigma_y: p_b,
                yielded: true,
            }
        } else {
            NodeStress {
                sigma: (sigma_e + self.damping * (-v_n).max(0.0)).min(p_b),
                z_p,
                sigma_y,
                yielded: false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: PressureLaw = PressureLaw {
        n: 1.1,
        k_e: 1e8,
        damping: 0.0,
    };
    const GK: f64 = 8e5;

    /// A rut node (compacted 30 mm, yielded at γ k z_p^n) under a 5 mm deposit: z from z_ref.
    fn rut() -> (f64, f64, f64) {
        let (z_p, loose) = (0.035, 0.005);
        (z_p, GK * (z_p - loose).powf(LAW.n), loose)
    }

    #[test]
    fn a_loose_layer_on_a_rut_is_pressed_under_its_own_bekker_law() {
        let (z_p, sigma_y, loose) = rut();
        // pressed 2 mm into the layer: γ k (0.002)^n, the surface follows (plastic), z_p kept
        let s = LAW.stress_loose(z_p + 0.002, 0.0, z_p, sigma_y, loose, 0.0, GK, 0.0);
        let p = GK * 0.002f64.powf(LAW.n);
        assert!((s.stress.sigma - p).abs() < 1e-9 * p, "{s:?} against {p}");
        assert_eq!(s.stress.z_p, z_p);
        assert!((s.pressed - 0.002).abs() < 1e-15 && (s.loose - 0.003).abs() < 1e-15);
        // the next step presses 1 mm more: the layer remembers its 2 mm
        let z = z_p + 0.002 - s.pressed + 0.001;
        let t = LAW.stress_loose(z, 0.0, z_p, sigma_y, s.loose, s.loose_sink, GK, 0.0);
        let p3 = GK * 0.003f64.powf(LAW.n);
        assert!(
            (t.stress.sigma - p3).abs() < 1e-9 * p3,
            "{t:?} against {p3}"
        );
        // against the same node with the deposit counted as compacted soil (the default law):
        // the unloading stiffness takes it far higher
        let stiff = LAW.stress_with(
            z_p + 0.002,
            (z_p + 0.002f64).powf(LAW.n),
            z_p,
            sigma_y,
            GK,
            0.0,
        );
        assert!(stiff.sigma > 20.0 * s.stress.sigma, "{stiff:?}");
    }

    #[test]
    fn a_loose_layer_pressed_through_hands_the_rest_to_the_soil_below() {
        let (z_p, sigma_y, loose) = rut();
        // 7 mm: the 5 mm layer is pressed out, the soil below meets 2 mm at its own reference
        let s = LAW.stress_loose(z_p + 0.007, 0.0, z_p, sigma_y, loose, 0.0, GK, 0.0);
        let zb = z_p + 0.002;
        let below = LAW.stress_with(zb, zb.powf(LAW.n), z_p, sigma_y, GK, 0.0);
        assert_eq!(s.stress, below);
        assert_eq!((s.loose, s.loose_sink, s.pressed), (0.0, 0.0, loose));
    }

    #[test]
    fn a_loose_layer_as_strong_as_the_soil_below_joins_it() {
        // on fresh soil (σ_y = 0) a deposit is part of one virgin column: the default law
        let s = LAW.stress_loose(0.004, 0.004f64.powf(LAW.n), 0.0, 0.0, 0.005, 0.0, GK, 0.0);
        let fresh = LAW.stress_with(0.004, 0.004f64.powf(LAW.n), 0.0, 0.0, GK, 0.0);
        assert_eq!(s.stress, fresh);
        assert_eq!((s.loose, s.pressed), (0.0, 0.0));
    }

    #[test]
    fn a_loose_layer_books_the_same_crushing_work_pressed_at_once_or_in_steps() {
        // the 5 mm layer on the rut: its own law γ k u^n stays below σ_y, so the work is
        // γ k L^(n+1) / (n+1) whether it goes in one step (a rim edge covering it at once)
        // or in a hundred
        let (z_p, sigma_y, loose) = rut();
        let exact = GK * loose.powf(LAW.n + 1.0) / (LAW.n + 1.0);
        let once = LAW.stress_loose(z_p + 0.007, 0.0, z_p, sigma_y, loose, 0.0, GK, 0.0);
        assert!(
            (once.work - exact).abs() < 1e-12 * exact,
            "pressed through at once: {} J/m² against {exact}",
            once.work
        );
        // the stress of the soil below times the layer: what σ · pressed booked before
        assert!(once.stress.sigma * loose > 2.0 * exact, "{once:?}");
        let (mut left, mut sink, mut work) = (loose, 0.0, 0.0);
        for _ in 0..100 {
            let s = LAW.stress_loose(z_p + loose / 100.0, 0.0, z_p, sigma_y, left, sink, GK, 0.0);
            work += s.work;
            left = s.loose;
            sink = s.loose_sink;
        }
        assert!(
            (work - exact).abs() < 1e-9 * exact,
            "pressed in 100 steps: {work} J/m² against {exact}"
        );
        // a layer whose own law would pass σ_y: capped there (it joins the soil below)
        let low = GK * 0.002f64.powf(LAW.n);
        let capped = LAW.stress_loose(z_p + 0.007, 0.0, z_p, low, loose, 0.0, GK, 0.0);
        let expect = GK * 0.002f64.powf(LAW.n + 1.0) / (LAW.n + 1.0) + low * 0.003;
        assert!(
            (capped.work - expect).abs() < 1e-9 * expect,
            "capped: {} J/m² against {expect}",
            capped.work
        );
    }

    #[test]
    fn the_loose_sigma_alone_is_the_stress_of_the_whole_law_bit_for_bit() {
        // every branch: out of contact, no layer, pressed into the layer (below and above
        // the yield pressure of the soil beneath), pressed through; elastic and yielding
        // soil below; slip-sinkage's n_z ≠ n and n_z = 1; a rim moving down and up
        let (z_p0, sigma_y0, _) = rut();
        let mut cases = 0;
        for law in [
            LAW,
            PressureLaw {
                damping: 2e4,
                ..LAW
            },
        ] {
            for n_z in [1.0, LAW.n, 1.35] {
                for (z_p, sigma_y) in [(0.0, 0.0), (z_p0, sigma_y0), (z_p0, 0.3 * sigma_y0)] {
                    for loose in [0.0, 0.001, 0.005] {
                        for loose_sink in [0.0, 0.0015] {
                            for k in 0..=60 {
                                let z = z_p - 0.002 + 0.0002 * k as f64;
                                for v_n in [-0.05, 0.0, 0.05] {
                                    // (as the rim's caller took it: NaN below 0, unread)
                                    let zn = if n_z == 1.0 { z } else { powf1(z, n_z) };
                                    let whole = law
                                        .stress_loose(
                                            z, zn, z_p, sigma_y, loose, loose_sink, GK, v_n,
                                        )
                                        .stress
                                        .sigma;
                                    let alone = law.loose_sigma(
                                        z, n_z, z_p, sigma_y, loose, loose_sink, GK, v_n,
                                    );
                                    assert_eq!(
                                        alone.to_bits(),
                                        whole.to_bits(),
                                        "z {z}, n_z {n_z}, z_p {z_p}, σ_y {sigma_y}, loose \
                                         {loose}, sink {loose_sink}, v_n {v_n}: {alone} \
                                         against {whole}"
                                    );
                                    cases += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(cases, 2 * 3 * 3 * 3 * 2 * 61 * 3);
    }
}
