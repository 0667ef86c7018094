//! Multi-fidelity optimisation (issue 11): the search screens designs at a cheap fidelity
//! (the analytic Wong–Reece level or a coarse grid), the finalists are re-ranked at the
//! fine one (`[finalists] set`), and this module says how much the ranking changed.
//!
//! The finalists are the search's best distinct designs in search order. Their ranks at the
//! two fidelities are compared by Kendall's τ_b (pairs ordered alike minus pairs ordered
//! oppositely, tie-corrected; 1 = the same order, −1 = reversed) and Spearman's ρ (the
//! correlation of the ranks, ties given their mean rank), and the design chosen at the fine
//! level is named by its search rank. Failures (+inf) tie with one another and rank last.

/// How the finalists' order changed from the search to the re-evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Reranking {
    /// Rank (1 = best) at the fine level of the finalist with search rank k + 1.
    pub fine_rank: Vec<usize>,
    pub kendall_tau: f64,
    pub spearman_rho: f64,
    /// Search rank (1 = best) of the design chosen at the fine level.
    pub chosen_search_rank: usize,
    /// Mean |fine − search| objective over the finalists finite at both levels: the
    /// screening level's error where it matters.
    pub mean_abs_change: f64,
    /// Wall time per evaluation (s) in the search and in the re-evaluation, and their ratio.
    pub search_s_per_eval: f64,
    pub fine_s_per_eval: f64,
}

impl Reranking {
    /// Compare the objectives of the finalists (in search order) at the search and the fine
    /// level. `None` for fewer than two finalists.
    pub fn new(
        search: &[f64],
        fine: &[f64],
        search_s_per_eval: f64,
        fine_s_per_eval: f64,
    ) -> Option<Self> {
        let n = search.len();
        if n < 2 || fine.len() != n {
            return None;
        }
        let fine_rank = ordinal_ranks(fine);
        let chosen = (0..n)
            .min_by(|&a, &b| fine_rank[a].cmp(&fine_rank[b]))
            .unwrap_or(0);
        let both: Vec<(f64, f64)> = search
            .iter()
            .zip(fine)
            .filter(|(s, f)| s.is_finite() && f.is_finite())
            .map(|(&s, &f)| (s, f))
            .collect();
        let mean_abs_change = if both.is_empty() {
            f64::NAN
        } else {
            both.iter().map(|(s, f)| (f - s).abs()).sum::<f64>() / both.len() as f64
        };
        Some(Self {
            fine_rank,
            kendall_tau: kendall_tau_b(search, fine),
            spearman_rho: spearman_rho(search, fine),
            chosen_search_rank: chosen + 1,
            mean_abs_change,
            search_s_per_eval,
            fine_s_per_eval,
        })
    }

    /// How much more a fine evaluation costs than a screening one.
    pub fn cost_ratio(&self) -> f64 {
        if self.search_s_per_eval > 0.0 {
            self.fine_s_per_eval / self.search_s_per_eval
        } else {
            f64::INFINITY
        }
    }

    /// One sentence for reports and the terminal.
    pub fn summary(&self) -> String {
        let moved = if self.chosen_search_rank == 1 {
            "the search's best stayed best".to_string()
        } else {
            format!(
                "the design chosen was the search's number {}",
                self.chosen_search_rank
            )
        };
        format!(
            "re-ranking {} finalists: Kendall τ = {:.2}, Spearman ρ = {:.2}; {moved}; mean \
             |Δobjective| {:.4}; a re-evaluation cost {:.3} s against {:.2e} s per screening \
             evaluation ({:.0}×)",
            self.fine_rank.len(),
            self.kendall_tau,
            self.spearman_rho,
            self.mean_abs_change,
            self.fine_s_per_eval,
            self.search_s_per_eval,
            self.cost_ratio()
        )
    }
}

/// The ordering key: +inf and NaN (failures) compare equal and last.
fn key(x: f64) -> f64 {
    if x.is_finite() { x } else { f64::INFINITY }
}

/// Ranks 1..=n, ties broken by position (for naming a rank).
fn ordinal_ranks(x: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| key(x[a]).total_cmp(&key(x[b])).then(a.cmp(&b)));
    let mut rank = vec![0; x.len()];
    for (r, &i) in order.iter().enumerate() {
        rank[i] = r + 1;
    }
    rank
}

/// Ranks with ties given their mean rank (for Spearman's ρ).
fn fractional_ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| key(x[a]).total_cmp(&key(x[b])));
    let mut rank = vec![0.0; x.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && key(x[order[end]]) == key(x[order[start]]) {
            end += 1;
        }
        let mean = (start + end + 1) as f64 / 2.0;
        for &i in &order[start..end] {
            rank[i] = mean;
        }
        start = end;
    }
    rank
}

/// Kendall's τ_b: (concordant − discordant) / √((n₀ − t_x)(n₀ − t_y)); 0 where either side
/// is all ties.
fn kendall_tau_b(x: &[f64], y: &[f64]) -> f64 {
    let (mut concordant, mut discordant, mut ties_x, mut ties_y) = (0i64, 0i64, 0i64, 0i64);
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let dx = key(x[i]).total_cmp(&key(x[j])) as i64;
            let dy = key(y[i]).total_cmp(&key(y[j])) as i64;
            match (dx, dy) {
                (0, 0) => {}
                (0, _) => ties_x += 1,
                (_, 0) => ties_y += 1,
                _ if dx == dy => concordant += 1,
                _ => discordant += 1,
            }
        }
    }
    let nx = (concordant + discordant + ties_y) as f64;
    let ny = (concordant + discordant + ties_x) as f64;
    if nx == 0.0 || ny == 0.0 {
        return 0.0;
    }
    (concordant - discordant) as f64 / (nx * ny).sqrt()
}

/// Spearman's ρ: Pearson's correlation of the fractional ranks; 0 where either side is all
/// ties.
fn spearman_rho(x: &[f64], y: &[f64]) -> f64 {
    let (rx, ry) = (fractional_ranks(x), fractional_ranks(y));
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        return 0.0;
    }
    sxy / (sxx * syy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_order_reversed_and_one_swap() {
        let search = [1.0, 2.0, 3.0, 4.0];
        let same = Reranking::new(&search, &[10.0, 20.0, 30.0, 40.0], 1e-5, 1.0).unwrap();
        assert_eq!(same.kendall_tau, 1.0);
        assert!((same.spearman_rho - 1.0).abs() < 1e-15);
        assert_eq!(same.chosen_search_rank, 1);
        assert_eq!(same.fine_rank, vec![1, 2, 3, 4]);

        let reversed = Reranking::new(&search, &[4.0, 3.0, 2.0, 1.0], 1e-5, 1.0).unwrap();
        assert_eq!(reversed.kendall_tau, -1.0);
        assert!((reversed.spearman_rho + 1.0).abs() < 1e-15);
        assert_eq!(reversed.chosen_search_rank, 4);
        assert!((reversed.mean_abs_change - 2.0).abs() < 1e-15);

        // one adjacent swap of 4: 5 concordant, 1 discordant pair → τ = 4/6; Σd² = 2 →
        // ρ = 1 − 6·2/(4·15) = 0.8
        let swap = Reranking::new(&search, &[2.0, 1.0, 3.0, 4.0], 1e-5, 1.0).unwrap();
        assert!((swap.kendall_tau - 4.0 / 6.0).abs() < 1e-15);
        assert!((swap.spearman_rho - 0.8).abs() < 1e-12);
        assert_eq!(swap.chosen_search_rank, 2);
        assert!((swap.cost_ratio() - 1e5).abs() < 1e-6);
    }

    #[test]
    fn failures_tie_last_and_one_finalist_is_no_ranking() {
        // two fine failures tie: pairs (0,1), (0,2) concordant... τ_b with one tie in y
        let r =
            Reranking::new(&[1.0, 2.0, 3.0], &[1.0, f64::INFINITY, f64::NAN], 1.0, 2.0).unwrap();
        // concordant 2, discordant 0, ties in y only 1: τ_b = 2 / √(3·2)
        assert!((r.kendall_tau - 2.0 / 6f64.sqrt()).abs() < 1e-15);
        assert_eq!(r.chosen_search_rank, 1);
        assert_eq!(r.fine_rank, vec![1, 2, 3]);
        assert!((r.mean_abs_change - 0.0).abs() < 1e-15);
        assert!(r.spearman_rho.is_finite());
        assert!(Reranking::new(&[1.0], &[1.0], 1.0, 1.0).is_none());
    }
}
