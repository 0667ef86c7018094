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
    /// Which clamp set b_eff: 0 none, 1 the least width max(2h, the soil's smallest
    /// calibrated plate), 2 the negative-k_c minimum.
    pub clamp: u8,
    /// Mean Bekker pressure with γ = 1 (Pa), for the γ exponent.
    pub mean_pressure: f64,
    /// Extent of the patch along the base x and y axes (m).
    pub extent: [f64; 2],
}

/// Scratch of [`label`]: the runs of consecutive contact nodes in each row and a
/// union–find forest over them.
#[derive(Debug, Clone, Default)]
pub struct LabelScratch {
    /// (row, first column, last column) of each run, in raster order.
    runs: Vec<(usize, usize, usize)>,
    /// Union–find parent of each run; a root is the first run of its component.
    parent: Vec<u32>,
    /// Patch index of each run.
    patch: Vec<u32>,
}

/// Label the 8-connected components of `contact` (dense over `win`); `label[k]` gets the
/// patch index or `u32::MAX`. Patches are numbered in the raster order (row by row) of their
/// first node. By runs: each row's runs of consecutive contact nodes join the runs of the
/// row below that they touch (8-connected: overlapping or diagonally adjacent), so the cost
/// is a scan of the flags plus a few unions per row, not eight tests per node. Returns the
/// number of patches.
pub fn label(win: &Window, contact: &[bool], label: &mut [u32], s: &mut LabelScratch) -> usize {
    for l in label.iter_mut() {
        *l = u32::MAX;
    }
    let (ni, nj) = (win.ni, win.nj);
    s.runs.clear();
    s.parent.clear();
    let mut prev = 0..0;
    for lj in 0..nj {
        let row = &contact[lj * ni..(lj + 1) * ni];
        let start = s.runs.len();
        let mut li = 0;
        while li < ni {
            if !row[li] {
                li += 1;
                continue;
            }
            let first = li;
            while li < ni && row[li] {
                li += 1;
            }
            let last = li - 1;
            let r = s.runs.len() as u32;
            s.runs.push((lj, first, last));
            s.parent.push(r);
            for p in prev.clone() {
                let (_, a0, a1) = s.runs[p];
                if a0 <= last + 1 && first <= a1 + 1 {
                    // union by the smaller index: the root stays the component's first run
                    let (ra, rb) = (find(&mut s.parent, p as u32), find(&mut s.parent, r));
                    let (lo, hi) = (ra.min(rb), ra.max(rb));
                    s.parent[hi as usize] = lo;
                }
            }
        }
        prev = start..s.runs.len();
    }
    // patch numbers in the order of the components' first runs
    s.patch.clear();
    let mut n = 0u32;
    for r in 0..s.runs.len() {
        let root = find(&mut s.parent, r as u32) as usize;
        let l = if root == r {
            n += 1;
            n - 1
        } else {
            s.patch[root]
        };
        s.patch.push(l);
        let (lj, first, last) = s.runs[r];
        label[lj * ni + first..=lj * ni + last].fill(l);
    }
    n as usize
}

/// Adds the node count of each patch of the last [`label`] (the lengths of its runs) into
/// `patches[p].nodes`.
pub fn count_nodes(s: &LabelScratch, patches: &mut [Patch]) {
    for (&(_, first, last), &p) in s.runs.iter().zip(&s.patch) {
        patches[p as usize].nodes += last - first + 1;
    }
}

/// Root of run `r`, halving the path on the way.
fn find(parent: &mut [u32], mut r: u32) -> u32 {
    while parent[r as usize] != r {
        let up = parent[parent[r as usize] as usize];
        parent[r as usize] = up;
        r = up;
    }
    r
}

/// Contour length of each patch by marching squares over the window; adds into
/// `patches[p].contour`. `phi` is z − z_p where the object is seen (`tri != NO_HIT`).
/// `bbox` bounds the contact nodes (inside `win`): only the cells with a corner in it are
/// visited (the others hold no contact corner and add nothing).
#[allow(clippy::too_many_arguments)]
pub fn contour_lengths(
    win: &Window,
    bbox: &Window,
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
    // cell (ci, cj) has corners ci..=ci + 1, cj..=cj + 1 (window-local)
    let (bi0, bj0) = ((bbox.i0 - win.i0) as usize, (bbox.j0 - win.j0) as usize);
    let ci_range = bi0.saturating_sub(1)..(bi0 + bbox.ni).min(win.ni - 1);
    let cj_range = bj0.saturating_sub(1)..(bj0 + bbox.nj).min(win.nj - 1);
    let ni = win.ni;
    for cj in cj_range {
        // the cell's lower and upper corner rows
        let (r0, r1) = (&contact[cj * ni..][..ni], &contact[(cj + 1) * ni..][..ni]);
        for ci in ci_range.clone() {
            let inside = [r0[ci], r0[ci + 1], r1[ci + 1], r1[ci]];
            let count = inside.iter().map(|&b| usize::from(b)).sum::<usize>();
            if count == 0 || count == 4 {
                continue;
            }
            let idx = |c: usize| (cj + CORNER[c].1) * ni + ci + CORNER[c].0;
            let k = [idx(0), idx(1), idx(2), idx(3)];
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The flood fill the run labelling replaced: 8-neighbours from each start node in raster
    /// order.
    fn flood_fill(win: &Window, contact: &[bool]) -> (Vec<u32>, usize) {
        let (ni, nj) = (win.ni, win.nj);
        let mut label = vec![u32::MAX; ni * nj];
        let mut n = 0u32;
        let mut stack = Vec::new();
        for start in 0..ni * nj {
            if !contact[start] || label[start] != u32::MAX {
                continue;
            }
            label[start] = n;
            stack.push(start);
            while let Some(k) = stack.pop() {
                let (li, lj) = (k % ni, k / ni);
                for b in lj.saturating_sub(1)..=(lj + 1).min(nj - 1) {
                    for a in li.saturating_sub(1)..=(li + 1).min(ni - 1) {
                        let q = b * ni + a;
                        if contact[q] && label[q] == u32::MAX {
                            label[q] = n;
                            stack.push(q);
                        }
                    }
                }
            }
            n += 1;
        }
        (label, n as usize)
    }

    #[test]
    fn run_labels_match_the_flood_fill_on_random_fields() {
        // a small xorshift: fields from sparse specks to nearly full, with snakes and
        // diagonal-only links among them
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        let mut rnd = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut scratch = LabelScratch::default();
        for case in 0..400 {
            let (ni, nj) = (1 + (rnd() % 23) as usize, 1 + (rnd() % 19) as usize);
            let fill = (case % 10) as u64;
            let win = Window {
                i0: -3,
                j0: 5,
                ni,
                nj,
            };
            let contact: Vec<bool> = (0..ni * nj).map(|_| rnd() % 10 < fill).collect();
            let (want, n_want) = flood_fill(&win, &contact);
            let mut got = vec![7; ni * nj];
            let n_got = label(&win, &contact, &mut got, &mut scratch);
            assert_eq!(
                (n_got, &got),
                (n_want, &want),
                "case {case}: {ni} x {nj} window, fill {fill}/10: run labels against the \
                 flood fill"
            );
        }
    }
}
