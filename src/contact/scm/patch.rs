//! Contact patches (DESIGN.md §6.3): 8-connected components of the contact nodes of one
//! object, their area A, contour length L and effective width b_eff = 2A/L with its clamps.
//!
//! A = (number of contact nodes) h², the area the forces act on. L is the length of the
//! marching-squares contour of the field φ = z − z_p (object depth below the deformed
//! surface: positive in contact). Along an edge whose two nodes both see the object the
//! crossing is interpolated linearly in φ, so the front and rear edges of a wheel patch sit
//! where the rim meets the surface; where one node sees no object (beyond a plate's rim or a
//! wheel's side) the crossing is the mid-point. On a grid-aligned rectangle this L is exact;
//! on a disc the mid-point staircase reads about 5 % long (b_eff 5 % short), which moves a
//! plate's Bekker stiffness by less than 0.4 % for the catalogue soils (the k_c/b term is
//! at most 7 % of k at r = 0.05 m).
//!
//! Reads: the window's contact flags and φ. Writes: patch labels and patch figures.

use super::raster::{NO_HIT, Window};

/// Figures of one patch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Patch {
    /// Contact nodes.
    pub nodes: usize,
    /// A (m²).
    pub area: f64,
    /// L (m).
    pub contour: f64,
    /// 2A/L before clamps (m).
    pub b_raw: f64,
    /// After clamps (m).
    pub b_eff: f64,
    /// Which clamp set b_eff: 0 none, 1 the grid minimum 2h, 2 the negative-k_c minimum.
    pub clamp: u8,
    /// Mean Bekker pressure with γ = 1 (Pa), for the γ exponent.
    pub mean_pressure: f64,
    /// Extent of the patch along the base x and y axes (m).
    pub extent: [f64; 2],
}

/// Label the 8-connected components of `contact` (dense over `win`); `label[k]` gets the
/// patch index or `u32::MAX`. `stack` is scratch. Returns the number of patches.
pub fn label(win: &Window, contact: &[bool], label: &mut [u32], stack: &mut Vec<usize>) -> usize {
    for l in label.iter_mut() {
        *l = u32::MAX;
    }
    // stack entries pack the node as lj << HALF | li (no division per visited node)
    const HALF: u32 = usize::BITS / 2;
    let (ni, nj) = (win.ni, win.nj);
    let mut n = 0u32;
    for sj in 0..nj {
        for si in 0..ni {
            let start = sj * ni + si;
            if !contact[start] || label[start] != u32::MAX {
                continue;
            }
            label[start] = n;
            stack.clear();
            stack.push(sj << HALF | si);
            while let Some(e) = stack.pop() {
                let (li, lj) = (e & ((1 << HALF) - 1), e >> HALF);
                if li > 0 && lj > 0 && li + 1 < ni && lj + 1 < nj {
                    // an interior node (all of them on an SCM window, whose edge nodes lie
                    // outside the object): the eight neighbours without bounds tests, in the
                    // same order
                    for b in lj - 1..=lj + 1 {
                        let row = b * ni;
                        for a in li - 1..=li + 1 {
                            let q = row + a;
                            if contact[q] && label[q] == u32::MAX {
                                label[q] = n;
                                stack.push(b << HALF | a);
                            }
                        }
                    }
                    continue;
                }
                for b in lj.saturating_sub(1)..=(lj + 1).min(nj - 1) {
                    for a in li.saturating_sub(1)..=(li + 1).min(ni - 1) {
                        let q = b * ni + a;
                        if contact[q] && label[q] == u32::MAX {
                            label[q] = n;
                            stack.push(b << HALF | a);
                        }
                    }
                }
            }
            n += 1;
        }
    }
    n as usize
}

/// Contour length of each patch by marching squares over the window; adds into
/// `patches[p].contour`. `phi` is z − z_p where the object is seen (`tri != NO_HIT`).
pub fn contour_lengths(
    win: &Window,
    h: f64,
    contact: &[bool],
    phi: &[f64],
    tri: &[u32],
    label: &[u32],
    patches: &mut [Patch],
) {
    if win.ni < 2 || win.nj < 2 {
        return;
    }
    // corner order around a cell: (0,0), (1,0), (1,1), (0,1)
    const CORNER: [(usize, usize); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];
    for cj in 0..win.nj - 1 {
        for ci in 0..win.ni - 1 {
            let idx = |c: usize| (cj + CORNER[c].1) * win.ni + ci + CORNER[c].0;
            let k = [idx(0), idx(1), idx(2), idx(3)];
            let inside = [contact[k[0]], contact[k[1]], contact[k[2]], contact[k[3]]];
            let count = inside.iter().filter(|&&b| b).count();
            if count == 0 || count == 4 {
                continue;
            }
            let p = k
                .iter()
                .zip(&inside)
                .find(|(_, b)| **b)
                .map(|(q, _)| label[*q])
                .unwrap_or(u32::MAX);
            if p == u32::MAX {
                continue;
            }
            // crossing position along each edge e = corner c → c+1, in cell units
            let mut pts = [(0.0, 0.0); 4];
            let mut has = [false; 4];
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if inside[a] == inside[b] {
                    continue;
                }
                let s = if tri[k[a]] != NO_HIT && tri[k[b]] != NO_HIT {
                    let (pa, pb) = (phi[k[a]], phi[k[b]]);
                    if pa != pb {
                        (pa / (pa - pb)).clamp(0.0, 1.0)
                    } else {
                        0.5
                    }
                } else {
                    0.5
                };
                let (xa, ya) = (CORNER[a].0 as f64, CORNER[a].1 as f64);
                let (xb, yb) = (CORNER[b].0 as f64, CORNER[b].1 as f64);
                pts[e] = (xa + s * (xb - xa), ya + s * (yb - ya));
                has[e] = true;
            }
            let dist =
                |u: (f64, f64), v: (f64, f64)| ((u.0 - v.0).powi(2) + (u.1 - v.1).powi(2)).sqrt();
            let len = if count == 2 && inside[0] == inside[2] {
                // saddle: 8-connectivity joins the two contact corners, so each segment cuts
                // off one outside corner
                if !inside[1] {
                    dist(pts[0], pts[1]) + dist(pts[2], pts[3])
                } else {
                    dist(pts[3], pts[0]) + dist(pts[1], pts[2])
                }
            } else {
                let mut e = [0usize; 2];
                let mut m = 0;
                for (q, &b) in has.iter().enumerate() {
                    if b && m < 2 {
                        e[m] = q;
                        m += 1;
                    }
                }
                dist(pts[e[0]], pts[e[1]])
            };
            patches[p as usize].contour += len * h;
        }
    }
}
