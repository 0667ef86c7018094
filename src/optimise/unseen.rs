//! Variables an evaluation cannot see: a grouser count, shape or thickness searched on a soil
//! grid coarser than the grousers. There the SCM takes a grousered wheel as the cylinder
//! through its grouser tips (`contact::objects::grid_resolves_grousers`), so such a variable
//! changes the wheel's mass and nothing else, and the search would pick it for its mass. The
//! check runs at the baseline design, on every scene, at the search's settings and at the
//! finalists'.

use super::driver::baseline_values;
use super::evaluate::{Evaluator, Point};
use super::objective::{Objective, ProblemKind};
use crate::contact::objects::grid_resolves_grousers;
use crate::scene::{Preset, fidelity};

/// Design keys that only the grouser geometry on a resolving grid responds to (the height
/// also sets the tip cylinder's radius, so it is seen on any grid).
const GROUSER_GEOMETRY_KEYS: [&str; 4] = [
    "wheel.grousers.count",
    "wheel.grousers.thickness",
    "wheel.grousers.shape",
    "wheel.grousers.chevron_angle",
];

/// One message per variable and fidelity (the search's, the finalists') that leaves a grouser
/// variable unseen on some scene, naming the scene, its grid and the spacing that would
/// resolve the grousers. Empty when every grouser variable is seen (or there is none).
pub fn unseen_variables(obj: &Objective) -> Vec<String> {
    let ProblemKind::Simulation { concepts, .. } = &obj.problem else {
        return Vec::new();
    };
    let grouser_vars: Vec<_> = obj
        .space
        .variables
        .iter()
        .filter(|v| GROUSER_GEOMETRY_KEYS.contains(&v.key.as_str()))
        .collect();
    if grouser_vars.is_empty() {
        return Vec::new();
    }
    let (values, _) = baseline_values(obj);
    let mut fidelities = vec![("the search's settings", Vec::new())];
    let final_set = obj.finalist_overrides();
    if !final_set.is_empty() {
        fidelities.push(("the finalists' settings", final_set));
    }
    let mut out = Vec::new();
    for (at, extra_set) in fidelities {
        let evaluator = Evaluator {
            extra_set,
            ..Evaluator::new(std::sync::Arc::new(obj.clone()))
        };
        // the first scene (and concept) that leaves the grousers unresolved
        let mut unresolved = None;
        for concept in 0..concepts.len() {
            let mut values = values.clone();
            if obj.concept_variable {
                values[0] = concept as f64;
            }
            let point = Point {
                u: obj.space.encode(&values),
                values,
                crn_seed: 0,
            };
            // a baseline that cannot be built fails in the run itself, with its message
            let Ok((model, scenes)) = evaluator.model_and_scenes(&point) else {
                continue;
            };
            // the thinnest grousers of the model (none: nothing to resolve)
            let thin = model
                .wheels
                .iter()
                .filter_map(|w| w.params.grousers)
                .map(|g| g.thickness)
                .fold(f64::INFINITY, f64::min);
            if !thin.is_finite() {
                continue;
            }
            for (entry, scene) in obj.scenes().iter().zip(&scenes) {
                if scene.soil().is_none() {
                    continue;
                }
                // the analytic level has no grid: its wheel is smooth, at the tip radius
                let why = if scene.fidelity.preset == Preset::Analytic {
                    Some(
                        "the analytic level models a smooth wheel at the grouser-tip radius (a \
                         screen picks such a variable for its mass alone: re-rank enough \
                         finalists on a grid that resolves the grousers)"
                            .into(),
                    )
                } else {
                    let h = fidelity::resolve(&model, scene).grid_spacing;
                    (!grid_resolves_grousers(h, thin)).then(|| {
                        format!(
                            "the grid spacing {h:.4} m is coarser than the baseline's {thin:.4} m \
                             grousers, so the soil model takes the wheel as the cylinder through \
                             their tips"
                        )
                    })
                };
                if let Some(why) = why {
                    unresolved = Some((entry.name.clone(), why, thin));
                    break;
                }
            }
            if unresolved.is_some() {
                break;
            }
        }
        let Some((scene, why, thickness)) = unresolved else {
            continue;
        };
        for v in &grouser_vars {
            out.push(format!(
                "variable {} ({}) is unseen at {at}: on scene {scene} {why}, and the variable \
                 changes only the mass; a grid of fidelity.grid_spacing={thickness:.4} or finer \
                 sees it",
                v.name, v.key
            ));
        }
    }
    out
}
