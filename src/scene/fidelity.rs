//! Resolution defaults derived from the model and the scene (grid spacing, time step, mesh
//! spacing), with the presets `coarse` (×2), `normal`, `fine` (×½), and the checks that come
//! with them (a grid coarser than the grousers).

use super::Scene;
use crate::design::PlateShape;
use crate::model::Model;

/// The resolved resolution of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolution {
    /// SCM grid spacing h (m).
    pub grid_spacing: f64,
    /// Time step (s).
    pub dt: f64,
    /// Wheel-mesh circumferential vertex spacing (m).
    pub vertex_spacing: Option<f64>,
    /// Warnings about the choice.
    pub warnings: Vec<String>,
}

/// The grouser figures the grid spacing depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrouserSpacing {
    /// Grouser thickness t (m).
    pub thickness: f64,
    /// Grouser height (m), from the rim to the tip.
    pub height: f64,
    /// Number of grousers around the rim.
    pub count: u32,
}

/// Smallest distance of the grouser pitch in grid spacings, p/h, from a whole number that the
/// default grid keeps. A grid commensurate with the pitch (p/h a whole number) puts every
/// grouser of the patch at the same phase against the nodes, so their coverage errors add
/// instead of averaging out: the grousered single wheel of the wheels tests (r 0.25 m, 16
/// grousers of 8 mm, mss-d, s = 0.7) pulls 155–166 N at p/h = 12.9, 14, 17.0 and 20, and
/// 147–150 N at p/h = 14.3, 14.5, 15.7, 19.5, 19.8, 26.5 and 38.8 (the converged value is
/// about 148 N).
pub const PITCH_CLEARANCE: f64 = 0.25;

/// Normal-preset grid spacing for a wheel of radius r and width b: about b/15 and r/20 (a
/// contact patch of 15 × 10 nodes or more), no coarser than the grouser thickness t and a
/// quarter of the grouser pitch p where the wheel has grousers (every tip covers a node
/// row: grousers do not flicker in and out of contact), adjusted so the width is an odd
/// number of spacings — a wheel centred on a node row then covers exactly its width — and,
/// with grousers, so the tip pitch is at least [`PITCH_CLEARANCE`] spacings from a whole
/// number of them (the next odd counts are tried).
pub fn wheel_grid_spacing(r: f64, b: f64, grousers: Option<GrouserSpacing>, factor: f64) -> f64 {
    let mut target = (b / 15.0).min(r / 20.0);
    let pitch = grousers.map(|g| (std::f64::consts::TAU / g.count.max(1) as f64, g));
    if let Some((angle, g)) = pitch {
        target = target.min(g.thickness).min(angle * r / 4.0);
    }
    let target = factor * target;
    // grousers bound the spacing from above; a plain wheel takes the nearest count
    let n = if grousers.is_some() {
        (b / target).ceil()
    } else {
        (b / target).round()
    };
    let mut n = n.max(3.0) as u64;
    if n.is_multiple_of(2) {
        n += 1;
    }
    if let Some((angle, g)) = pitch {
        let tip_pitch = angle * (r + g.height);
        let clear = |n: u64| {
            let ratio = tip_pitch * n as f64 / b;
            (ratio - ratio.round()).abs() >= PITCH_CLEARANCE
        };
        // p/h moves by 2p/b per step of two: a few steps find a clear count unless the
        // pitch is nearly a multiple of b/2 (then the first count is kept)
        if let Some(m) = (0..8).map(|k| n + 2 * k).find(|&m| clear(m)) {
            n = m;
        }
    }
    b / n as f64
}

/// Resolve the fidelity of a scene for a model.
pub fn resolve(model: &Model, scene: &Scene) -> Resolution {
    let f = scene.fidelity.preset.factor();
    let mut warnings = Vec::new();
    let plate = match (scene.plate.radius, scene.plate.length, scene.plate.width) {
        (Some(radius), _, _) => Some(PlateShape::Circle { radius }),
        (None, Some(length), Some(width)) => Some(PlateShape::Rectangle { length, width }),
        _ => model.plate.map(|p| p.shape),
    };
    let derived_h = if let Some(shape) = plate.filter(|_| model.wheels.is_empty()) {
        // a plate edge resolved by 20 nodes per radius (or per half width)
        match shape {
            PlateShape::Circle { radius } => f * radius / 20.0,
            PlateShape::Rectangle { length, width } => f * length.min(width) / 40.0,
        }
    } else {
        model
            .wheels
            .iter()
            .map(|w| {
                // the coarse preset is for screening whole rovers: it keeps the rim's
                // spacing and warns that the grousers are not resolved (below)
                let resolve_grousers = !matches!(scene.fidelity.preset, super::Preset::Coarse);
                let grousers =
                    w.params
                        .grousers
                        .filter(|_| resolve_grousers)
                        .map(|g| GrouserSpacing {
                            thickness: g.thickness,
                            height: g.height,
                            count: g.count,
                        });
                wheel_grid_spacing(w.params.radius, w.params.width, grousers, f)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let derived_h = if derived_h.is_finite() {
        derived_h
    } else {
        0.01 * f
    };
    let h = scene.fidelity.grid_spacing.unwrap_or(derived_h);
    for w in &model.wheels {
        if let Some(g) = w.params.grousers
            && !crate::contact::objects::grid_resolves_grousers(h, g.thickness)
            && scene.soil().is_some()
        {
            warnings.push(format!(
                "grid spacing {h:.4} m is coarser than the grouser thickness {:.4} m of {}: \
                 the wheel is modelled as the cylinder through its grouser tips, shearing soil \
                 on soil, which loses pull in the rut of a wheel ahead where resolved grousers \
                 gain it (README, known limitations); use --set fidelity.grid_spacing={:.4} to \
                 resolve the grousers",
                g.thickness, w.name, g.thickness
            ));
            break;
        }
    }
    for w in &model.wheels {
        if let Some(fr) = w.params.flexible
            && scene.soil().is_some()
        {
            let arc = std::f64::consts::TAU * w.params.radius / fr.segments.max(1) as f64;
            if arc < h {
                warnings.push(format!(
                    "{}'s flexible rim has {} segments of {arc:.4} m arc, shorter than the grid \
                     spacing {h:.4} m: a segment may cover no soil node and its deflection \
                     flickers; use at most {} segments or a grid of {arc:.4} m",
                    w.name,
                    fr.segments,
                    (std::f64::consts::TAU * w.params.radius / h).floor() as u64
                ));
                break;
            }
        }
    }
    let r_min = model
        .wheels
        .iter()
        .map(|w| w.params.radius)
        .fold(f64::INFINITY, f64::min);
    let vertex_spacing = scene.fidelity.vertex_spacing.or_else(|| {
        // the object finer than the soil ("wheel resolution higher than soil resolution"):
        // facets of h/2 keep the single-wheel benchmark's drawbar pull within 0.1 % of a
        // 4× finer mesh (facets of h: 1 % low and noisy, as facets alias with the nodes)
        let nominal = if r_min.is_finite() {
            f * std::f64::consts::TAU * r_min / 128.0
        } else {
            f64::INFINITY
        };
        let v = nominal.min(h / 2.0);
        v.is_finite().then_some(v)
    });
    Resolution {
        grid_spacing: h,
        dt: scene.fidelity.dt.unwrap_or(5e-4 * f),
        vertex_spacing,
        warnings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grousered_grid_is_odd_across_the_width_and_clear_of_the_pitch() {
        let g = GrouserSpacing {
            thickness: 0.008,
            height: 0.01,
            count: 16,
        };
        let (r, b) = (0.25, 0.15);
        let tip_pitch = std::f64::consts::TAU * (r + g.height) / 16.0;
        for factor in [1.0, 0.5, 0.25] {
            let h = wheel_grid_spacing(r, b, Some(g), factor);
            let n = (b / h).round();
            assert!(
                (b / h - n).abs() < 1e-9 && n as u64 % 2 == 1,
                "{b} / {h} = {}",
                b / h
            );
            assert!(h <= factor * g.thickness, "h {h} above the thickness");
            let ratio = tip_pitch / h;
            assert!(
                (ratio - ratio.round()).abs() >= PITCH_CLEARANCE,
                "factor {factor}: p/h = {ratio:.3} within {PITCH_CLEARANCE} of a whole number"
            );
        }
        // the first odd count (19, p/h = 12.93) is commensurate and skipped: 21 (p/h = 14.29)
        assert!((b / wheel_grid_spacing(r, b, Some(g), 1.0) - 21.0).abs() < 1e-9);
        // a plain wheel keeps its nearest odd count
        assert!((b / wheel_grid_spacing(r, b, None, 1.0) - 15.0).abs() < 1e-9);
    }
}
