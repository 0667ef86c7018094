//! Soil flow (DESIGN.md §6.8–6.9; the seeds' "Soil Surface Update"): displacement,
//! deposition and erosion of the soil an object pushes aside, and slip-sinkage by
//! excavation.
//!
//! **Displacement.** A node's displaced volume in a step is its plastic increment,
//! dV = Δz_p h². It splits by the seed's velocity ratios with the object's surface velocity
//! v at the node (DESIGN.md §6.8): dV_h = dV |v_h|²/|v|² flows in the base plane,
//! dV_v = dV |v_v|²/|v|² is compacted; below 1e-4 m/s all of it is compacted. A rolling
//! wheel's rim mostly plunges into the soil at its front, so little flows; a braked wheel's
//! rim slides forward and bulldozes; a slipping wheel's rim slides backward and throws the
//! soil behind.
//!
//! **Deposition.** dV_h goes to the patch's border nodes j ahead of the flow
//! ((r_j − r_i) · v̂_h > 0), weighted by cos θ / distance and normalised, so the deposited
//! volume is exactly dV_h; deposits raise z_ref (humps push back: bulldozing). With no
//! border node ahead the volume is compacted (counted).
//!
//! **Excavation** (`scm.slip_sinkage = "excavation"`): at a node whose shear is mobilised to
//! failure (|j| ≥ 3K, τ ≥ 95 % of its strength) the slipping surface carries a layer
//! ε |v_t| dt of soil (ε the soil's `excavation_coefficient`) and drops it at the border
//! behind, in the direction the surface slides. Volume is conserved.
//!
//! **Erosion.** Between nodes not in contact, material slides down wherever the slope
//! measured against gravity exceeds tan ψ, by Gauss–Seidel sweeps (each pair moves half the
//! excess, at most the material its upper node holds above z0) until no pair whose upper node
//! still holds such material exceeds tan ψ by more than [`EROSION_TOLERANCE`], or
//! [`EROSION_SWEEPS`] sweeps; the residual is reported. A base slope steeper than ψ does not
//! avalanche: pristine soil holds no material above z0.
//!
//! **Loose deposits** (`scm.loose_deposits`, on by default): a deposit or eroded soil is
//! kept as a node's loose top layer (`Node::loose`), pressed under its own Bekker law and out
//! of z_ref (`PressureLaw::stress_loose`; the pressed volume is displaced again, counted as
//! `pressed`), and only loose soil erodes; deposits and erosion keep out of the room under
//! an object (what does not fit is compacted, `roofed`). Off, deposits join the column and
//! erosion moves anything above z0.
//!
//! Reads: the committed and proposed window of an object, the node velocities. Writes: z_ref
//! deposits and transfers (through the grid), counters.

use super::raster::Window;
use crate::terrain::{Node, SoilGrid};

/// Slope excess (rise over run beyond tan ψ) accepted at the end of erosion.
pub const EROSION_TOLERANCE: f64 = 1e-3;
/// Most Gauss–Seidel sweeps per step.
pub const EROSION_SWEEPS: usize = 30;
/// Nodes beyond an object's window that erosion may reach in one step.
pub const EROSION_MARGIN: i64 = 2;
/// Below this surface speed everything is compaction (m/s).
const V_MIN: f64 = 1e-4;

/// Volume bookkeeping (m³) and erosion figures.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FlowCounters {
    pub displaced: f64,
    pub compacted: f64,
    pub deposited: f64,
    pub excavated: f64,
    pub eroded: f64,
    /// Loose soil pressed out of nodes' top layers (m³): z_ref fell by it, and it is part of
    /// `displaced`. So the volume above z0 is `deposited − pressed` (excavation takes as
    /// much as it drops).
    pub pressed: f64,
    /// Displaced volume compacted because no border node lay ahead of the flow.
    pub unplaced: f64,
    /// Displaced volume compacted because the border nodes it went to lay under the object,
    /// with no room between their surface and its underside.
    pub roofed: f64,
    /// Largest |displaced − compacted − deposited| of a step (m³): the bookkeeping residual.
    pub residual: f64,
    /// Largest slope excess left after erosion (rise/run beyond tan ψ).
    pub erosion_residual: f64,
    pub erosion_sweeps: u64,
    /// Flow passes (one per `scm.flow_interval`), when held volumes are spread.
    pub passes: u64,
    /// Objects' flow passes between those, because their contact moved with flow held.
    pub early_passes: u64,
    /// Erosion passes (one per `scm.erosion_interval`).
    pub erosion_passes: u64,
    /// Erosion passes (per object) that stopped at the sweep cap.
    pub erosion_capped: u64,
}

/// Per-node flow inputs of one object's window, filled by the contact stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NodeFlow {
    /// The object's surface velocity at the node (base frame, m/s).
    pub v: [f64; 3],
    /// The tangential part of the surface velocity (base frame, m/s): the face sliding.
    pub slide: [f64; 3],
    /// Tangential slip speed |v_t| (m/s) where the shear is at failure, else 0.
    pub failure_slip: f64,
}

/// The border nodes of a window's contact patches (nodes out of contact touching a contact
/// node), as plain arrays so that the weight loop of [`spread`] vectorises.
#[derive(Debug, Clone, Default)]
pub struct Border {
    /// Dense window index of each border node.
    node: Vec<usize>,
    /// Its window-local coordinates (node units; whole numbers, exact in f32), then padding
    /// to a whole number of chunks of eight (see [`Border::pad`]).
    x: Vec<f32>,
    y: Vec<f32>,
    /// 1 for a border node, 0 for padding: each weight is multiplied by it.
    mask: Vec<f32>,
    /// One weight per border node (scratch of [`spread`]).
    w: Vec<f32>,
    /// Deposit height at each border node (m), summed over the step's sources in order.
    dep: Vec<f64>,
    /// The excavated part of it (m), kept apart: it is placed whole.
    exc: Vec<f64>,
    /// Per column of the row being searched (scratch): a contact node in it, in the row
    /// or a row beside it.
    near: Vec<bool>,
}

impl Border {
    fn clear(&mut self) {
        self.node.clear();
        self.x.clear();
        self.y.clear();
        self.mask.clear();
    }

    fn push(&mut self, k: usize, li: usize, lj: usize) {
        self.node.push(k);
        self.x.push(li as f32);
        self.y.push(lj as f32);
        self.mask.push(1.0);
    }

    /// Pad the coordinates to a multiple of eight entries, and size the weights and deposits
    /// to them (zeros), so that [`spread`] runs whole chunks of eight only: no scalar tail
    /// (about a seventh of its instructions at 70 border nodes). A pad lies far outside the
    /// window (|Δr|² > 0 from every node, so its weight is finite) and its mask is 0, so its
    /// weight is +0.0 from every source and its deposit stays 0.
    fn pad(&mut self) {
        while !self.x.len().is_multiple_of(8) {
            self.x.push(PAD_AT);
            self.y.push(PAD_AT);
            self.mask.push(0.0);
        }
        let n = self.x.len();
        for v in [&mut self.dep, &mut self.exc] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.w.clear();
        self.w.resize(n, 0.0);
    }
}

/// Where a border's padding lies (node units): outside every window, which starts at 0.
const PAD_AT: f32 = -1.0e4;

/// The horizontal share of the displaced volume held at its source nodes between flow
/// passes (`scm.flow_interval`): per node of an object's window the volume and its
/// volume-weighted direction, spread over the border at the next pass as one source. Zero
/// everywhere but at the nodes of `list`.
#[derive(Debug, Clone, Default)]
pub struct Pending {
    /// Per window node: [volume (m³), Σ volume · dir_x, Σ volume · dir_y] (base plane).
    at: Vec<[f64; 3]>,
    /// The window nodes holding volume, in the order they first took some.
    list: Vec<usize>,
    /// Scratch of [`Pending::remap`].
    spare: Vec<[f64; 3]>,
}

impl Pending {
    /// The volume held (m³).
    pub fn volume(&self) -> f64 {
        self.list.iter().fold(0.0, |s, &k| s + self.at[k][0])
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Size to a window of `n` nodes: the window it was remapped to, or any window while
    /// nothing is held (all zeros then).
    pub fn resize(&mut self, n: usize) {
        self.at.resize(n, [0.0; 3]);
    }

    /// Hold `volume` (m³) at window node `k`, flowing along the unit direction `dir`.
    fn add(&mut self, k: usize, volume: f64, dir: [f64; 2]) {
        let a = &mut self.at[k];
        if a[0] == 0.0 {
            self.list.push(k);
        }
        a[0] += volume;
        a[1] += volume * dir[0];
        a[2] += volume * dir[1];
    }

    /// Carry the held volume from window `from` to window `to` (the object's window moved).
    /// Returns the volume at nodes `to` does not hold (m³): the caller compacts it.
    pub fn remap(&mut self, from: &Window, to: &Window) -> f64 {
        self.spare.clear();
        self.spare.resize(to.len(), [0.0; 3]);
        let mut dropped = 0.0;
        let mut kept = 0;
        for m in 0..self.list.len() {
            let k = self.list[m];
            let (i, j) = from.node(k);
            if to.contains(i, j) {
                let q = to.index(i, j);
                self.spare[q] = self.at[k];
                self.list[kept] = q;
                kept += 1;
            } else {
                dropped += self.at[k][0];
            }
        }
        self.list.truncate(kept);
        std::mem::swap(&mut self.at, &mut self.spare);
        dropped
    }

    /// Drop everything held (zeroing the nodes of `list`).
    fn clear(&mut self) {
        for &k in &self.list {
            self.at[k] = [0.0; 3];
        }
        self.list.clear();
    }
}

/// Spread `volume` over the border nodes ahead of direction `dir` (unit, base plane) from
/// the node at window-local (`fi`, `fj`) (node units), adding heights to the border's
/// deposits. The weight cos θ / d is (Δr · dir)⁺ / |Δr|²: no square roots. Returns the volume
/// placed (0 when no border node lies ahead). `avx2`: the CPU supports AVX2 (the AVX2 kernel
/// is used).
///
/// The weights are computed in f32 (Δr is whole node units, exact; the division correctly
/// rounded, so the same on every CPU), eight at a time: in f64 the weights' loop waited on
/// its divisions (four per instruction) and on one chain of additions. They only share out
/// the volume: their sum and the deposits are in f64, so the volume placed is `volume` to
/// f64 round-off whatever the weights' precision.
#[inline(always)]
fn spread(
    h: f64,
    border: &mut Border,
    (fi, fj): (f32, f32),
    dir: [f64; 2],
    volume: f64,
    avx2: bool,
) -> f64 {
    let n = border.x.len();
    let Border {
        x, y, mask, w, dep, ..
    } = border;
    let (x, y, mask, w, dep) = (&x[..n], &y[..n], &mask[..n], &mut w[..n], &mut dep[..n]);
    let dir = [dir[0] as f32, dir[1] as f32];
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is true only on a CPU that supports AVX2 (`simd::with_avx2`).
        return unsafe { spread_avx2(x, y, mask, fi, fj, dir, h, volume, w, dep) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = avx2;
    spread_kernel(x, y, mask, fi, fj, dir, h, volume, w, dep)
}

/// [`spread_kernel`] written out in AVX2: the same IEEE operations in the same order (so the
/// same results), eight weights at a time, each chunk's weights joining the eight f64
/// partial sums as they are computed (no second pass over `w` for the sum; two chains of
/// additions, not one). The border is padded to whole chunks of eight ([`Border::pad`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn spread_avx2(
    x: &[f32],
    y: &[f32],
    mask: &[f32],
    fi: f32,
    fj: f32,
    dir: [f32; 2],
    h: f64,
    volume: f64,
    w: &mut [f32],
    dep: &mut [f64],
) -> f64 {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_add_ps, _mm256_castps256_ps128, _mm256_cvtps_pd, _mm256_div_ps,
        _mm256_extractf128_ps, _mm256_loadu_ps, _mm256_max_ps, _mm256_mul_ps, _mm256_set1_ps,
        _mm256_setzero_pd, _mm256_setzero_ps, _mm256_storeu_pd, _mm256_storeu_ps, _mm256_sub_ps,
    };
    let n = whole_chunks([x.len(), y.len(), mask.len(), w.len(), dep.len()]);
    let (w, x, y, mask, dep) = (&mut w[..n], &x[..n], &y[..n], &mask[..n], &mut dep[..n]);
    // partial sums of lanes 0–3 and 4–7 of each chunk of eight
    let (mut acc, mut acc_hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    let (vfi, vfj) = (_mm256_set1_ps(fi), _mm256_set1_ps(fj));
    let (d0, d1) = (_mm256_set1_ps(dir[0]), _mm256_set1_ps(dir[1]));
    let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
    for k in (0..n).step_by(8) {
        // SAFETY: k + 8 ≤ n, the length of x, y, mask and w
        let (bx, by, m) = unsafe {
            (
                _mm256_loadu_ps(x.as_ptr().add(k)),
                _mm256_loadu_ps(y.as_ptr().add(k)),
                _mm256_loadu_ps(mask.as_ptr().add(k)),
            )
        };
        let (dx, dy) = (_mm256_sub_ps(bx, vfi), _mm256_sub_ps(by, vfj));
        let along = _mm256_add_ps(_mm256_mul_ps(dx, d0), _mm256_mul_ps(dy, d1));
        // max(along, +0): along where along > 0, else +0.0 (as the scalar select)
        let ahead = _mm256_max_ps(along, zero);
        let d2 = _mm256_max_ps(
            _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
            one,
        );
        let v = _mm256_mul_ps(_mm256_div_ps(ahead, d2), m);
        // SAFETY: as above
        unsafe { _mm256_storeu_ps(w.as_mut_ptr().add(k), v) };
        acc = _mm256_add_pd(acc, _mm256_cvtps_pd(_mm256_castps256_ps128(v)));
        acc_hi = _mm256_add_pd(acc_hi, _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v)));
    }
    let mut lanes = [0.0_f64; 8];
    // SAFETY: `lanes` holds eight f64
    unsafe {
        _mm256_storeu_pd(lanes.as_mut_ptr(), acc);
        _mm256_storeu_pd(lanes.as_mut_ptr().add(4), acc_hi);
    }
    place(w, dep, sum_lanes(&lanes), h, volume)
}

/// The weight cos θ / d of a border node at (dx, dy) from the source (node units), looking
/// along `dir`: (Δr · dir)⁺ / |Δr|², times its `mask` (1, or 0 for padding). |Δr|² is at
/// least 1 between distinct nodes; it is held to 1, so that a held source that is now a
/// border node itself ([`Pending`]) gives itself the weight 0.
#[inline(always)]
fn weight(dx: f32, dy: f32, dir: [f32; 2], mask: f32) -> f32 {
    let along = dx * dir[0] + dy * dir[1];
    let ahead = if along > 0.0 { along } else { 0.0 };
    ahead / (dx * dx + dy * dy).max(1.0) * mask
}

/// Raise the deposits `dep` by the share w / `wsum` of `volume` (m³; heights in m on cells
/// h × h). Returns the volume placed: 0 when no weight is positive.
#[inline(always)]
fn place(w: &[f32], dep: &mut [f64], wsum: f64, h: f64, volume: f64) -> f64 {
    if wsum <= 0.0 {
        return 0.0;
    }
    let scale = volume / (h * h) / wsum;
    // a zero weight adds +0.0 (the deposits hold no −0.0): the same sums as skipping it
    for (d, &v) in dep.iter_mut().zip(w.iter()) {
        *d += scale * f64::from(v);
    }
    volume
}

/// The spread's common length of slices of `lens`, in whole chunks of eight (a padded
/// border loses nothing).
#[inline(always)]
fn whole_chunks(lens: [usize; 5]) -> usize {
    lens.into_iter().fold(usize::MAX, usize::min) / 8 * 8
}

/// The eight partial sums of the weights, added in one fixed order.
#[inline(always)]
fn sum_lanes(a: &[f64; 8]) -> f64 {
    ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]))
}

/// The weights of border nodes at (x, y) seen from (fi, fj) (node units; |Δr|² held to at
/// least 1, see [`weight`]; `mask` 0 marks padding) into `w`, their sum (in f64) in
/// eight interleaved partial sums, and the deposits `dep` (one per border node) raised by
/// the normalised share of `volume`. The border is padded to whole chunks of eight
/// ([`Border::pad`]); a shorter remainder would be left out. Branch-free over plain slices,
/// so that both loops vectorise.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn spread_kernel(
    x: &[f32],
    y: &[f32],
    mask: &[f32],
    fi: f32,
    fj: f32,
    dir: [f32; 2],
    h: f64,
    volume: f64,
    w: &mut [f32],
    dep: &mut [f64],
) -> f64 {
    let n = whole_chunks([x.len(), y.len(), mask.len(), w.len(), dep.len()]);
    let (w, x, y, mask, dep) = (&mut w[..n], &x[..n], &y[..n], &mask[..n], &mut dep[..n]);
    for (((w, &bx), &by), &m) in w.iter_mut().zip(x).zip(y).zip(mask) {
        *w = weight(bx - fi, by - fj, dir, m);
    }
    let mut acc = [0.0_f64; 8];
    for c in w.chunks_exact(8) {
        for l in 0..8 {
            acc[l] += f64::from(c[l]);
        }
    }
    place(w, dep, sum_lanes(&acc), h, volume)
}

/// Displacement, deposition and excavation of one object's window. `nodes` is the
/// committed soil, `next` the proposed, read and written at contact nodes only (these lie in
/// `cbox`, window-local node offsets) (its z_p
/// already advanced; excavation lowers its z_ref here), `contact` the contact flags, `roof` the height of the object's underside
/// over each node (+∞ where it is not above; `None`: deposits are not held to it), `flow`
/// the node velocities. Deposit heights
/// (m, along the base normal) go to `dep`, which must hold the object's `dep` of the last
/// call resized with zeros (this call clears the last call's border nodes in it, all it
/// wrote); `border` is the object's own scratch, kept between calls. With `flow_on` false the
/// plastic volume is all compaction (only excavation moves soil).
///
/// **Room under the object.** A border node under the object takes at most the room
/// between its surface and the object's underside: displaced soil cannot rise into the
/// object (a slipping wheel's grousers would otherwise fill the gaps between them and the
/// room under the rising rear rim with soil that the next grouser meets at once). What does
/// not fit is compacted, counted as `roofed`.
///
/// **Flow passes** (`scm.flow_interval`). The horizontal share of a node's displaced volume
/// is held at the node (`pending`) and spread at the next pass (`flush`: the interval is up,
/// or a node entered or left the object's contact, which moves the border), as one source
/// per node along its volume-weighted direction, over the border of that step. A node with
/// nothing held spreads at once in a pass step, so a pass every step is the per-step spread
/// exactly. The counters take a held volume when it is spread (displaced, deposited or
/// compacted alike), so displaced = compacted + deposited holds at every step; what is held
/// is `Pending::volume`. The border is built only in a pass step (or for excavation, which
/// is placed every step).
#[allow(clippy::too_many_arguments)]
pub fn displace(
    win: &Window,
    h: f64,
    dt: f64,
    flow_on: bool,
    flush: bool,
    pending: &mut Pending,
    excavation: Option<f64>,
    contact: &[bool],
    cbox: &Window,
    roof: Option<&[f64]>,
    nodes: &[Node],
    next: &mut [Node],
    flow: &[NodeFlow],
    border: &mut Border,
    dep: &mut [f64],
    c: &mut FlowCounters,
) {
    // the kernel chosen once per call, and the whole pass compiled for it (the spread kernel
    // inlined into it, not called through a dispatch per source node)
    super::simd::with_avx2(
        #[inline(always)]
        |avx2| {
            displace_with(
                win, h, dt, flow_on, flush, pending, excavation, contact, cbox, roof, nodes, next,
                flow, border, dep, c, avx2,
            )
        },
    )
}

/// [`displace`] with the spread kernel chosen (`avx2`: the CPU supports AVX2).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn displace_with(
    win: &Window,
    h: f64,
    dt: f64,
    flow_on: bool,
    flush: bool,
    pending: &mut Pending,
    excavation: Option<f64>,
    contact: &[bool],
    cbox: &Window,
    roof: Option<&[f64]>,
    nodes: &[Node],
    next: &mut [Node],
    flow: &[NodeFlow],
    border: &mut Border,
    dep: &mut [f64],
    c: &mut FlowCounters,
    avx2: bool,
) {
    // `dep` holds only the last call's deposits, at its border nodes (the caller resizes it
    // with zeros): clearing those clears it all, without a pass over the window
    for &b in &border.node {
        if let Some(d) = dep.get_mut(b) {
            *d = 0.0;
        }
    }
    // border: nodes out of contact touching a contact node (8-neighbourhood); the contact
    // nodes lie in `cbox`, so the border within one node of it
    border.clear();
    let (ni, nj) = (win.ni, win.nj);
    let (ci0, cj0) = (cbox.i0 as usize, cbox.j0 as usize);
    let (ci1, cj1) = (ci0 + cbox.ni, cj0 + cbox.nj);
    let (ri0, ri1) = (ci0.saturating_sub(1), (ci1 + 1).min(ni));
    // (no contact node: no border either; none needed between flow passes but for
    // excavation)
    let (rj0, rj1) = if cbox.is_empty() || !flush && excavation.is_none() {
        (0, 0)
    } else {
        (cj0.saturating_sub(1), (cj1 + 1).min(nj))
    };
    // (by rows: which columns hold a contact node in the row or the rows beside it, then
    // whether a node's column or a column beside it does: the same 3 × 3 test)
    let (ca0, ca1) = (ri0.saturating_sub(1), (ri1 + 1).min(ni));
    for lj in rj0..rj1 {
        let (b0, b1) = (lj.saturating_sub(1), (lj + 1).min(nj - 1));
        border.near.clear();
        border.near.resize(ca0, false);
        border
            .near
            .extend_from_slice(&contact[b0 * ni + ca0..b0 * ni + ca1]);
        for b in b0 + 1..=b1 {
            let row = &contact[b * ni + ca0..b * ni + ca1];
            for (n, &c) in border.near[ca0..ca1].iter_mut().zip(row) {
                *n |= c;
            }
        }
        let row = &contact[lj * ni..(lj + 1) * ni];
        for li in ri0..ri1 {
            if row[li] {
                continue;
            }
            let (a0, a1) = (li.saturating_sub(1), (li + 1).min(ni - 1));
            if border.near[a0] | border.near[li] | border.near[a1] {
                border.push(lj * ni + li, li, lj);
            }
        }
    }
    border.pad();
    let (mut displaced, mut compacted, mut deposited) = (0.0, 0.0, 0.0);
    for (k, li, lj) in (cj0..cj1).flat_map(|lj| (ci0..ci1).map(move |li| (lj * ni + li, li, lj))) {
        if !contact[k] {
            continue;
        }
        let at = (li as f32, lj as f32);
        // the plastic increment, and loose soil pressed out of the node's top layer (the
        // contact stage lowered z_ref by it; excavation comes below)
        let pressed = nodes[k].z_ref - next[k].z_ref;
        c.pressed += pressed * h * h;
        let dzp = (next[k].z_p - nodes[k].z_p) + pressed;
        let v = flow[k].v;
        let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if dzp > 0.0 {
            let dv = dzp * h * h;
            let vh2 = v[0] * v[0] + v[1] * v[1];
            // (|v| < V_MIN compared as squares: no square root per node)
            if !flow_on || v2 < V_MIN * V_MIN || vh2 <= 0.0 {
                displaced += dv;
                compacted += dv;
            } else {
                let dvh = dv * vh2 / v2;
                let vhn = vh2.sqrt();
                let dir = [v[0] / vhn, v[1] / vhn];
                if flush && pending.at[k][0] == 0.0 {
                    displaced += dv;
                    let placed = spread(h, border, at, dir, dvh, avx2);
                    deposited += placed;
                    compacted += dv - placed;
                    if placed == 0.0 {
                        c.unplaced += dvh;
                    }
                } else {
                    // held to the next pass: counted then
                    displaced += dv - dvh;
                    compacted += dv - dvh;
                    pending.add(k, dvh, dir);
                }
            }
        }
        // excavation: a layer dragged along by the slipping surface, dropped behind
        if let Some(eps) = excavation
            && flow[k].failure_slip > 0.0
        {
            let v = flow[k].slide;
            let vh2 = v[0] * v[0] + v[1] * v[1];
            // the soil goes where the surface slides (against the shear on the object)
            let layer = eps * flow[k].failure_slip * dt;
            if layer > 0.0 && vh2 > 0.0 {
                let vhn = vh2.sqrt();
                let vol = layer * h * h;
                // into the excavation buffer (spread adds to `dep`; swapped in and out, no copy)
                std::mem::swap(&mut border.dep, &mut border.exc);
                let placed = spread(h, border, at, [v[0] / vhn, v[1] / vhn], vol, avx2);
                std::mem::swap(&mut border.dep, &mut border.exc);
                if placed > 0.0 {
                    next[k].z_ref -= layer;
                    take_loose(&mut next[k], layer);
                    c.excavated += placed;
                }
            }
        }
    }
    // the held volumes, one source per node (in the order the nodes first took some)
    if flush {
        for &k in &pending.list {
            let [vol, sx, sy] = pending.at[k];
            let norm = sx.hypot(sy);
            displaced += vol;
            let placed = if norm > 0.0 {
                let at = ((k % ni) as f32, (k / ni) as f32);
                spread(h, border, at, [sx / norm, sy / norm], vol, avx2)
            } else {
                0.0
            };
            deposited += placed;
            compacted += vol - placed;
            if placed == 0.0 {
                c.unplaced += vol;
            }
        }
        pending.clear();
    }
    // into the window, each border node's deposit up to the room under the object
    let mut roofed = 0.0;
    for ((&b, &d), &e) in border.node.iter().zip(&border.dep).zip(&border.exc) {
        // (a border node is out of contact: the step left its surface as committed)
        let room = roof.map_or(f64::INFINITY, |r| (r[b] - nodes[b].surface() - e).max(0.0));
        let fits = d.min(room);
        roofed += (d - fits) * h * h;
        dep[b] += fits + e;
    }
    deposited -= roofed;
    compacted += roofed;
    c.roofed += roofed;
    c.displaced += displaced;
    c.compacted += compacted;
    c.deposited += deposited;
    c.residual = c.residual.max((displaced - compacted - deposited).abs());
}

/// Whether a pair with heights `a`, `b` is steeper than its `rise`: its excess |a − b| − rise
/// is positive (the pair test's own expression).
#[inline(always)]
fn exceeds(a: f64, b: f64, rise: f64) -> bool {
    (a - b).abs() - rise > 0.0
}

/// The steep marks of the interior nodes 1..n − 1 of a row (`h0`, n heights) with a row
/// above it (`h1`): whether a node's pair east, north, north-east or north-west (`rises` in
/// that order) exceeds its rise. `steep[0]` and `steep[n − 1]` are left as they are.
/// `avx2`: the CPU supports AVX2 (the AVX2 kernel is used).
#[inline(always)]
fn mark_steep_inner(h0: &[f64], h1: &[f64], rises: [f64; 4], steep: &mut [u8], avx2: bool) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is true only on a CPU that supports AVX2 (`simd::with_avx2`).
        return unsafe { mark_steep_inner_avx2(h0, h1, rises, steep) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = avx2;
    mark_steep_inner_kernel(h0, h1, rises, steep, 1)
}

/// [`mark_steep_inner`] from node `from` on, one node at a time.
#[inline(always)]
fn mark_steep_inner_kernel(h0: &[f64], h1: &[f64], rises: [f64; 4], steep: &mut [u8], from: usize) {
    let n = steep.len().min(h0.len()).min(h1.len());
    if n < 3 || from >= n - 1 {
        return;
    }
    let inner = steep[from..n - 1]
        .iter_mut()
        .zip(&h0[from..n - 1])
        .zip(&h0[from + 1..n])
        .zip(&h1[from..n - 1])
        .zip(&h1[from + 1..n])
        .zip(&h1[from - 1..n - 2]);
    for (((((s, &a), &e), &nn), &ne), &nw) in inner {
        *s = (exceeds(a, e, rises[0])
            | exceeds(a, nn, rises[1])
            | exceeds(a, ne, rises[2])
            | exceeds(a, nw, rises[3])) as u8;
    }
}

/// [`mark_steep_inner`] written out in AVX2, four nodes at a time: the same IEEE operations
/// (|Δ| by clearing the sign bit, as `f64::abs`; `>` as an ordered compare, false for NaN as
/// the scalar test), so the same marks; the last nodes one at a time.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn mark_steep_inner_avx2(h0: &[f64], h1: &[f64], rises: [f64; 4], steep: &mut [u8]) {
    use std::arch::x86_64::{
        _CMP_GT_OQ, _mm256_andnot_pd, _mm256_cmp_pd, _mm256_loadu_pd, _mm256_movemask_pd,
        _mm256_or_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_sub_pd,
    };
    // byte k of EXPAND[b] is bit k of b: four marks from a compare's four sign bits
    const EXPAND: [u32; 16] = {
        let mut t = [0u32; 16];
        let mut b = 0;
        while b < 16 {
            let mut k = 0;
            while k < 4 {
                t[b] |= (((b >> k) & 1) as u32) << (8 * k);
                k += 1;
            }
            b += 1;
        }
        t
    };
    let n = steep.len().min(h0.len()).min(h1.len());
    if n < 3 {
        return;
    }
    let sign = _mm256_set1_pd(-0.0);
    let zero = _mm256_setzero_pd();
    let r = rises.map(|x| _mm256_set1_pd(x));
    let mut li = 1;
    // nodes li..li + 4 read heights up to li + 4 ≤ n − 1 in both rows
    while li + 5 <= n {
        // SAFETY: li − 1 ≥ 0 and li + 4 + 1 ≤ n, the length of h0 and h1
        let (a, e, nn, ne, nw) = unsafe {
            (
                _mm256_loadu_pd(h0.as_ptr().add(li)),
                _mm256_loadu_pd(h0.as_ptr().add(li + 1)),
                _mm256_loadu_pd(h1.as_ptr().add(li)),
                _mm256_loadu_pd(h1.as_ptr().add(li + 1)),
                _mm256_loadu_pd(h1.as_ptr().add(li - 1)),
            )
        };
        let over = |b, rise| {
            let d = _mm256_andnot_pd(sign, _mm256_sub_pd(a, b));
            _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_sub_pd(d, rise), zero)
        };
        let any = _mm256_or_pd(
            _mm256_or_pd(over(e, r[0]), over(nn, r[1])),
            _mm256_or_pd(over(ne, r[2]), over(nw, r[3])),
        );
        let bits = _mm256_movemask_pd(any) as usize & 15;
        steep[li..li + 4].copy_from_slice(&EXPAND[bits].to_le_bytes());
        li += 4;
    }
    mark_steep_inner_kernel(h0, h1, rises, steep, li);
}

/// The first index at or after `from` whose mark is not 0 (`marks.len()` if none), eight
/// marks at a time.
fn next_marked(marks: &[u8], from: usize) -> usize {
    let mut k = from;
    while let Some(bytes) = marks.get(k..k + 8) {
        let Ok(word) = <[u8; 8]>::try_from(bytes) else {
            break;
        };
        let w = u64::from_le_bytes(word);
        if w != 0 {
            return k + (w.trailing_zeros() / 8) as usize;
        }
        k += 8;
    }
    let rest = marks.get(k..).unwrap_or(&[]);
    rest.iter()
        .position(|&m| m != 0)
        .map_or(marks.len(), |p| k + p)
}

/// Take a layer `t` off the top of a node's column: its loose soil goes first.
pub(super) fn take_loose(n: &mut Node, t: f64) {
    if t >= n.loose {
        n.loose = 0.0;
        n.loose_sink = 0.0;
    } else {
        n.loose -= t;
    }
}

/// Scratch of [`erode`]: the rectangle's nodes and a flag byte per node.
#[derive(Debug, Clone, Default)]
pub struct ErosionScratch {
    nodes: Vec<Node>,
    /// [`HELD`], [`MATERIAL`] and [`MOVED`] bits: the pair test reads these bytes, not the
    /// nodes.
    flags: Vec<u8>,
    /// The surface height against gravity of each node, kept equal to its formula from the
    /// node (recomputed at every transfer).
    heights: Vec<f64>,
    /// The object's underside over each node (along the base normal; +∞ where none); empty
    /// without an object.
    roofs: Vec<f64>,
    /// Per row: may it hold material (see [`erode`]).
    rows: Vec<bool>,
    /// Per column: its term x up_x of the heights.
    cols: Vec<f64>,
    /// Per node of the row being swept: has it a pair steeper than tan ψ (1) or not (0);
    /// bytes, so that [`next_marked`] reads eight at a time.
    steep: Vec<u8>,
    /// The window of the last pass, if the pass wrote its `MOVED` nodes to the grid.
    wrote: Option<Window>,
}

impl ErosionScratch {
    /// The highest z_ref the last pass wrote (−∞: it wrote nothing).
    pub fn highest_moved(&self) -> f64 {
        let Some(w) = self.wrote else {
            return f64::NEG_INFINITY;
        };
        self.nodes[..w.len()]
            .iter()
            .zip(&self.flags)
            .filter(|(_, f)| **f & MOVED != 0)
            .fold(f64::NEG_INFINITY, |m, (n, _)| m.max(n.z_ref))
    }

    /// Copy what the last pass wrote to the grid into `nodes`, a copy of the grid over `win`:
    /// the nodes of `win` it moved (the others it left as they were).
    pub fn copy_moved(&self, win: &Window, nodes: &mut [Node]) {
        let Some(w) = self.wrote else {
            return;
        };
        let Some(both) = w.intersection(win) else {
            return;
        };
        for (_, i, j) in both.nodes() {
            let q = w.index(i, j);
            if self.flags[q] & MOVED != 0 {
                nodes[win.index(i, j)] = self.nodes[q];
            }
        }
    }
}

/// Flag: an object holds the node this step (it takes part in no pair).
const HELD: u8 = 1;
/// Flag: the node holds soil that may slide (above z0, or loose with `scm.loose_deposits`).
const MATERIAL: u8 = 2;
/// Flag: a transfer changed the node (it is written back).
const MOVED: u8 = 4;

/// Erosion over a rectangle of nodes (read from and written back to the grid). Nodes held
/// by an object this step (stamped `step`) take part in no pair. `up_b` is the world up
/// direction in the base frame (slopes are measured against gravity). `roof` is the object's
/// window and the height of its underside over each of its nodes (+∞ where it is not
/// above; `None`: no object): soil slides into the room under the object only up to its
/// underside (a pair whose lower node is full is settled). With `loose_only`
/// (`scm.loose_deposits`) only loose soil slides, and it stays loose where it lands; else
/// anything above z0 does.
#[allow(clippy::too_many_arguments)]
pub fn erode(
    grid: &mut SoilGrid,
    win: &Window,
    h: f64,
    tan_psi: f64,
    up_b: [f64; 3],
    step: u32,
    roof: Option<(&Window, &[f64])>,
    loose_only: bool,
    scratch: &mut ErosionScratch,
    c: &mut FlowCounters,
) {
    // the kernel chosen once per call, and the whole pass compiled for it (as `displace`)
    super::simd::with_avx2(
        #[inline(always)]
        |avx2| {
            erode_with(
                grid, win, h, tan_psi, up_b, step, roof, loose_only, scratch, c, avx2,
            )
        },
    )
}

/// [`erode`] with the steep-mark kernel chosen (`avx2`: the CPU supports AVX2).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn erode_with(
    grid: &mut SoilGrid,
    win: &Window,
    h: f64,
    tan_psi: f64,
    up_b: [f64; 3],
    step: u32,
    roof: Option<(&Window, &[f64])>,
    loose_only: bool,
    scratch: &mut ErosionScratch,
    c: &mut FlowCounters,
    avx2: bool,
) {
    let ErosionScratch {
        nodes: scratch,
        flags,
        heights,
        roofs,
        rows,
        cols,
        steep,
        wrote,
    } = scratch;
    *wrote = None;
    grid.read_window(win.i0, win.j0, win.ni, win.nj, scratch);
    // the roofs only with an object to hold the soil under (else +∞ everywhere: read as such)
    roofs.clear();
    if let Some((w, z)) = roof {
        // row by row: +∞ outside the object's window, its row of `z` copied inside (the
        // same values as testing each node)
        let (i_lo, i_hi) = (
            w.i0.max(win.i0),
            (w.i0 + w.ni as i64).min(win.i0 + win.ni as i64),
        );
        for lj in 0..win.nj {
            let j = win.j0 + lj as i64;
            let start = roofs.len();
            if i_lo < i_hi && j >= w.j0 && j < w.j0 + w.nj as i64 {
                let lead = (i_lo - win.i0) as usize;
                roofs.resize(start + lead, f64::INFINITY);
                let from = w.index(i_lo, j);
                roofs.extend_from_slice(&z[from..from + (i_hi - i_lo) as usize]);
            }
            roofs.resize(start + win.ni, f64::INFINITY);
        }
    }
    let roof_at = |roofs: &[f64], k: usize| {
        if roof.is_some() {
            roofs[k]
        } else {
            f64::INFINITY
        }
    };
    // what may slide: loose soil (`scm.loose_deposits`), else anything above z0
    let movable = |n: &Node| if loose_only { n.loose } else { n.z_ref - n.z0 };
    let has_material = |n: &Node| if movable(n) > 0.0 { MATERIAL } else { 0 };
    let (ni, nj) = (win.ni, win.nj);
    // height against gravity of the surface of local node (li, lj)
    let height = |n: &Node, li: usize, lj: usize| {
        let (x, y) = (li as f64 * h, lj as f64 * h);
        x * up_b[0] + y * up_b[1] + (n.z_ref - n.z_p) * up_b[2]
    };
    // the flags and heights, row by row (extended: no fill of the buffers first);
    // `rows[lj]`: may row lj hold material (set when any of its nodes has held some during
    // this call: a superset, so that a pair of rows without any is skipped whole, as its
    // pairs would all be)
    flags.clear();
    heights.clear();
    rows.clear();
    // the column terms x up_x of the heights, once per column
    cols.clear();
    cols.extend((0..ni).map(|li| li as f64 * h * up_b[0]));
    for (lj, nodes) in scratch.chunks_exact(ni).take(nj).enumerate() {
        let start = flags.len();
        flags.extend(
            nodes
                .iter()
                .map(|n| has_material(n) | if n.stamp == step { HELD } else { 0 }),
        );
        // (`height` with its column and row terms looked up: the same products and sums)
        let y_up = lj as f64 * h * up_b[1];
        heights.extend(
            nodes
                .iter()
                .zip(&cols[..])
                .map(|(n, &x_up)| x_up + y_up + (n.z_ref - n.z_p) * up_b[2]),
        );
        let any = flags[start..].iter().fold(0, |a, &f| a | f);
        rows.push(any & MATERIAL != 0);
    }
    // neighbour offsets: east, north, north-east, north-west
    let pairs: [(i64, i64); 4] = [(1, 0), (0, 1), (1, 1), (-1, 1)];
    // horizontal distance of each pair: the node offset without its component along up,
    // and the rise tan ψ allows over it
    let runs = pairs.map(|(di, dj)| {
        let (dx, dy) = (di as f64 * h, dj as f64 * h);
        let along = dx * up_b[0] + dy * up_b[1];
        (dx * dx + dy * dy - along * along).max(1e-24).sqrt()
    });
    let rises = runs.map(|run| tan_psi * run);
    // (every entry is set for each row swept)
    steep.clear();
    steep.resize(ni, 0);
    let mut moved_total = 0.0;
    let mut residual = 0.0_f64;
    let mut sweeps = 0;
    for _ in 0..EROSION_SWEEPS {
        sweeps += 1;
        residual = 0.0_f64;
        let mut moved = 0.0;
        for lj in 0..nj {
            // every pair of a node in row lj lies in rows lj and lj + 1: with no material in
            // either, none moves anything (and nothing else changes)
            let next_row = lj + 1 < nj;
            if !(rows[lj] || (next_row && rows[lj + 1])) {
                continue;
            }
            // which nodes of the row have a pair steeper than tan ψ (excess > 0, the pair
            // test's own expression: |Δ| is the test's dh bit for bit), from the heights now;
            // a transfer at node li changes heights in columns li − 1 ..= li + 1, so the
            // marks of nodes up to li + 2 no longer hold and those are tested in full
            {
                let h0 = &heights[lj * ni..][..ni];
                if next_row {
                    let h1 = &heights[(lj + 1) * ni..][..ni];
                    // the interior nodes in one pass (all four partners inside), then the ends
                    if ni >= 3 {
                        mark_steep_inner(h0, h1, rises, &mut steep[..ni], avx2);
                    }
                    for li in [0, ni - 1] {
                        let a = h0[li];
                        let mut st = exceeds(a, h1[li], rises[1]);
                        if li + 1 < ni {
                            st |=
                                exceeds(a, h0[li + 1], rises[0]) | exceeds(a, h1[li + 1], rises[2]);
                        }
                        if li > 0 {
                            st |= exceeds(a, h1[li - 1], rises[3]);
                        }
                        steep[li] = st as u8;
                    }
                } else {
                    for (s, w) in steep[..ni - 1].iter_mut().zip(h0.windows(2)) {
                        *s = exceeds(w[0], w[1], rises[0]) as u8;
                    }
                    steep[ni - 1] = 0;
                }
            }
            let mut stale_to = 0;
            let mut next = 0;
            while next < ni {
                let li = next;
                next += 1;
                // no pair steeper than tan ψ (and no transfer since that was found): every
                // pair below would be passed over, and so at every node up to the next one
                // marked (no transfer happens in between)
                if steep[li] == 0 && li >= stale_to {
                    next = next_marked(&steep[..ni], next);
                    continue;
                }
                let k = lj * ni + li;
                // a node held by an object this step takes part in no pair
                if flags[k] & HELD != 0 {
                    continue;
                }
                // no material at the node nor at any of its pair partners (read now: the
                // transfers so far are in): every pair below would be passed over
                let mut near = flags[k];
                if li + 1 < ni {
                    near |= flags[k + 1];
                }
                if next_row {
                    near |= flags[k + ni];
                    if li + 1 < ni {
                        near |= flags[k + ni + 1];
                    }
                    if li > 0 {
                        near |= flags[k + ni - 1];
                    }
                }
                if near & MATERIAL == 0 {
                    continue;
                }
                // the pairs east, north, north-east, north-west in that order, each only
                // where its partner lies inside
                macro_rules! pair {
                    ($a:expr, $b:expr, $p:expr) => {{
                        let (a, b, run, rise): (usize, usize, f64, f64) =
                            ($a, $b, runs[$p], rises[$p]);
                        let m = b * ni + a;
                        // only material above z0 moves: a pair with none on either side is
                        // settled
                        if (flags[k] | flags[m]) & MATERIAL != 0 && flags[m] & HELD == 0 {
                            let (hk, hm) = (heights[k], heights[m]);
                            let (up, lo, dh) = if hk >= hm {
                                (k, m, hk - hm)
                            } else {
                                (m, k, hm - hk)
                            };
                            let excess = dh - rise;
                            let material = movable(&scratch[up]);
                            if excess > 0.0 && material > 0.0 {
                                // moving half the excess levels the pair; never more than the
                                // material above z0 (a pair whose upper node gives all it holds
                                // is settled: it counts no residual)
                                let level = 0.5 * excess / up_b[2].max(1e-6);
                                let room = (roof_at(roofs, lo) - scratch[lo].surface()).max(0.0);
                                if level < material && level < room {
                                    residual = residual.max(excess / run);
                                }
                                let t = level.min(material).min(room);
                                if t > 0.0 {
                                    scratch[up].z_ref -= t;
                                    scratch[lo].z_ref += t;
                                    if loose_only {
                                        take_loose(&mut scratch[up], t);
                                        scratch[lo].loose += t;
                                    }
                                    let keep = HELD | MOVED;
                                    flags[up] =
                                        (flags[up] & keep) | has_material(&scratch[up]) | MOVED;
                                    flags[lo] =
                                        (flags[lo] & keep) | has_material(&scratch[lo]) | MOVED;
                                    let ((ui, uj), (wi, wj)) = if up == k {
                                        ((li, lj), (a, b))
                                    } else {
                                        ((a, b), (li, lj))
                                    };
                                    rows[uj] = true;
                                    rows[wj] = true;
                                    heights[up] = height(&scratch[up], ui, uj);
                                    heights[lo] = height(&scratch[lo], wi, wj);
                                    stale_to = li + 3;
                                    moved += t * h * h;
                                }
                            }
                        }
                    }};
                }
                if li + 1 < ni {
                    pair!(li + 1, lj, 0);
                }
                if next_row {
                    pair!(li, lj + 1, 1);
                    if li + 1 < ni {
                        pair!(li + 1, lj + 1, 2);
                    }
                    if li > 0 {
                        pair!(li - 1, lj + 1, 3);
                    }
                }
            }
        }
        moved_total += moved;
        if residual <= EROSION_TOLERANCE {
            break;
        }
    }
    // the residual is the largest excess the last sweep found (its own transfers move at
    // most that much, so the state it leaves is within it too)
    c.erosion_sweeps += sweeps as u64;
    if residual > EROSION_TOLERANCE {
        c.erosion_capped += 1;
    }
    c.erosion_residual = c.erosion_residual.max(residual);
    c.eroded += moved_total;
    if moved_total > 0.0 {
        // the nodes a transfer changed (the others are as read)
        grid.write_window_marked(win.i0, win.j0, win.ni, win.nj, scratch, flags, MOVED);
        *wrote = Some(*win);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_marked_finds_the_same_node_as_a_scan_one_by_one() {
        // every mark pattern of 19 nodes with up to two marks, from every start
        let n = 19;
        let mut cases = 0;
        for a in 0..=n {
            for b in a..=n {
                let mut marks = vec![0u8; n];
                for k in [a, b] {
                    if k < n {
                        marks[k] = 1;
                    }
                }
                for from in 0..=n {
                    let scan = (from..n).find(|&k| marks[k] != 0).unwrap_or(n);
                    let found = next_marked(&marks, from);
                    assert_eq!(found, scan, "marks at {a}, {b} (of {n}) from {from}");
                    cases += 1;
                }
            }
        }
        println!("next_marked agreed with the one-by-one scan in {cases} cases");
    }

    /// Whether the AVX2 kernels run here.
    fn avx2_detected() -> bool {
        #[cfg(target_arch = "x86_64")]
        return std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        false
    }

    #[test]
    fn the_avx2_spread_places_what_the_portable_one_does_and_conserves_volume() {
        // borders of every length 0..40 around random sources and directions
        let mut seed = 987_u64;
        let mut next = |m: u64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) % m
        };
        let (h, volume) = (0.01, 3.7e-7);
        let (mut placed_cases, mut own_cases) = (0, 0);
        // (and long ones: hundreds of chunks)
        for n in (0..40).chain([517, 1100]) {
            let mut border = Border::default();
            let side = if n < 40 { 30 } else { 120 };
            for _ in 0..n {
                border.push(0, next(side) as usize, next(side) as usize);
            }
            border.pad();
            let padded = border.x.len();
            assert!(
                padded % 8 == 0 && padded >= n && padded < n + 8,
                "padded {n} to {padded}"
            );
            let src = (next(side) as f32, next(side) as f32);
            // a held source may be a border node itself (it left the contact): it takes
            // nothing of its own volume
            let own = border.x[..n]
                .iter()
                .zip(&border.y)
                .position(|(&x, &y)| (x, y) == src);
            // (and the axes: a zero component)
            let a = match n % 8 {
                0 => 0.0,
                1 => std::f64::consts::FRAC_PI_2,
                2 => std::f64::consts::PI,
                _ => next(628) as f64 / 100.0,
            };
            let dir = [a.cos(), if n % 8 == 0 { 0.0 } else { a.sin() }];
            let mut portable = vec![0.0; padded];
            let dir32 = [dir[0] as f32, dir[1] as f32];
            let (x, y, mask) = (border.x.clone(), border.y.clone(), border.mask.clone());
            let p = spread_kernel(
                &x,
                &y,
                &mask,
                src.0,
                src.1,
                dir32,
                h,
                volume,
                &mut border.w,
                &mut portable,
            );
            let c = spread(h, &mut border, src, dir, volume, avx2_detected());
            assert_eq!(p, c, "border of {n}: placed");
            assert_eq!(border.dep, portable, "border of {n}: deposits");
            if let Some(m) = own {
                assert_eq!(
                    portable[m].to_bits(),
                    0,
                    "border of {n}: the source took some"
                );
                own_cases += 1;
            }
            // the padding takes nothing (+0.0 exactly)
            assert!(
                portable[n..].iter().all(|d| d.to_bits() == 0),
                "border of {n}: padding took {:?}",
                &portable[n..]
            );
            if p > 0.0 {
                let sum: f64 = portable.iter().sum::<f64>() * h * h;
                assert!(
                    (sum - volume).abs() <= 1e-14 * volume,
                    "border of {n}: deposits hold {sum:e} m³ of {volume:e}"
                );
                placed_cases += 1;
            }
        }
        assert!(placed_cases > 30, "only {placed_cases} borders took volume");
        assert!(own_cases > 0, "no border held its source");
        println!(
            "the spread kernels agreed on 42 borders ({placed_cases} placed volume, \
             {own_cases} held their source)"
        );
    }

    #[test]
    fn held_flow_volume_follows_its_nodes_when_the_window_moves() {
        let from = Window {
            i0: 10,
            j0: 20,
            ni: 4,
            nj: 3,
        };
        let to = Window { i0: 11, ..from };
        let mut p = Pending::default();
        p.resize(from.len());
        // (10, 21) leaves the window; (12, 21) twice, along two directions; (13, 22)
        p.add(from.index(10, 21), 1e-7, [1.0, 0.0]);
        p.add(from.index(12, 21), 2e-7, [1.0, 0.0]);
        p.add(from.index(12, 21), 2e-7, [0.0, -1.0]);
        p.add(from.index(13, 22), 4e-7, [0.6, 0.8]);
        assert_eq!(p.list.len(), 3, "a node is listed once");
        assert!((p.volume() - 9e-7).abs() < 1e-22, "held {}", p.volume());
        let dropped = p.remap(&from, &to);
        assert_eq!(dropped, 1e-7, "the node the window left");
        assert_eq!(p.at.len(), to.len());
        assert_eq!(p.at[to.index(12, 21)], [4e-7, 2e-7, -2e-7]);
        assert_eq!(p.at[to.index(13, 22)], [4e-7, 4e-7 * 0.6, 4e-7 * 0.8]);
        let held = p.at.iter().filter(|a| a[0] != 0.0).count();
        assert_eq!((held, p.list.len()), (2, 2), "nothing else is held");
        p.clear();
        assert!(p.at.iter().all(|a| *a == [0.0; 3]) && p.list.is_empty());
        assert_eq!(p.volume().to_bits(), 0, "an empty hold is +0 m³");
    }

    #[test]
    fn steep_marks_of_the_avx2_kernel_match_the_portable_ones() {
        // rows of every length 3..40 with heights on a coarse lattice (many pairs exactly at
        // their rise: excess 0, not steep), a NaN and an infinity among them
        let rises = [0.5, 0.25, 0.75, 0.75];
        let mut seed = 12345_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) % 8) as f64 * 0.25
        };
        let mut marked = 0;
        for n in 3..40 {
            let mut h0: Vec<f64> = (0..n).map(|_| next()).collect();
            let h1: Vec<f64> = (0..n).map(|_| next()).collect();
            if n > 10 {
                h0[5] = f64::NAN;
                h0[9] = f64::INFINITY;
            }
            let mut portable = vec![7u8; n];
            mark_steep_inner_kernel(&h0, &h1, rises, &mut portable, 1);
            let mut chosen = vec![7u8; n];
            let avx2 = avx2_detected();
            mark_steep_inner(&h0, &h1, rises, &mut chosen, avx2);
            assert_eq!(chosen, portable, "row of {n}: heights {h0:?} / {h1:?}");
            marked += portable.iter().filter(|&&m| m == 1).count();
        }
        println!("the kernels agreed on 37 rows ({marked} nodes marked steep)");
    }
}
