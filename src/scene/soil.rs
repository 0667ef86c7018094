//! Setting up the SCM for a scene: the grid over the base shape, the unloading stiffness
//! derived from the scene's reference sinkage (DESIGN.md §6.5), and the wheel–soil interface
//! of every contact object.

use super::Scene;
use super::rig::RigKind;
use crate::contact::scm::{ScmConfig, ScmContact};
use crate::contact::{ContactObject, ObjectKind};
use crate::design::PlateShape;
use crate::error::Error;
use crate::model::Model;
use crate::terrain::{BaseShape, Soil, SoilGrid, UnloadingStiffness};

/// The load (N) one contact object carries in the scene, as the rig sets it: the dead load
/// plus the moving weight on a test bed, the weight shared over the wheels on a rover.
pub fn reference_load(model: &Model, scene: &Scene) -> f64 {
    let g = scene.gravity;
    match scene.rig.kind {
        RigKind::Carriage | RigKind::Plate | RigKind::StepLoad | RigKind::FreeCarriage => {
            let moving: f64 = match model.vertical_dof {
                Some(v) => {
                    let b = model.dof_body[v];
                    (0..model.bodies.len())
                        .filter(|&i| model.is_ancestor(b, i))
                        .map(|i| model.bodies[i].inertial.mass)
                        .sum()
                }
                None => 0.0,
            };
            scene.rig.load.unwrap_or(0.0) + moving * g
        }
        _ => model.mass * g / model.wheels.len().max(1) as f64,
    }
}

/// The reference sinkage z_s (m): the plate sinkage under the mean pressure for a plate, and
/// for a wheel the full-chord static sinkage W = b k √(8 r) z^(n + ½) (uniform pressure over
/// the chord 2√(2 r z)), both with k = k_c/b + k_phi.
pub fn reference_sinkage(model: &Model, scene: &Scene, soil: &Soil) -> (f64, f64) {
    let w = reference_load(model, scene).max(1e-6);
    let plate = match (scene.plate.radius, scene.plate.length, scene.plate.width) {
        (Some(radius), _, _) => Some(PlateShape::Circle { radius }),
        (None, Some(length), Some(width)) => Some(PlateShape::Rectangle { length, width }),
        _ => model.plate.map(|p| p.shape),
    };
    if let (Some(shape), true) = (plate, model.wheels.is_empty()) {
        let (area, b) = match shape {
            PlateShape::Circle { radius } => (std::f64::consts::PI * radius * radius, radius),
            PlateShape::Rectangle { length, width } => {
                (length * width, length * width / (length + width))
            }
        };
        let k = soil.bekker_k(b).max(soil.k_phi * 1e-3);
        return (((w / area) / k).powf(1.0 / soil.n), b);
    }
    let (r, b) = model
        .wheels
        .first()
        .map_or((0.25, 0.15), |w| (w.params.r_ref, w.params.width));
    let k = soil.bekker_k(b).max(soil.k_phi * 1e-3);
    let z = (w / (b * k * (8.0 * r).sqrt())).powf(1.0 / (soil.n + 0.5));
    (z, b)
}

/// Build the SCM contact model of a scene.
pub fn build_scm(
    model: &Model,
    scene: &Scene,
    soil: &Soil,
    objects: &[ContactObject],
    grid_spacing: f64,
    warnings: &mut Vec<String>,
) -> Result<ScmContact, Error> {
    let base = match &scene.terrain.dem {
        Some(d) => BaseShape::Dem(d.clone()),
        None if scene.terrain.slope != 0.0 => BaseShape::Plane {
            slope: scene.terrain.slope,
        },
        None => BaseShape::Flat,
    };
    let grid = SoilGrid::new(grid_spacing, base)?;
    // γ = ρ g cos β: the soil's weight per volume along the base normal (side walls)
    let n_base = grid.rot_wb() * nalgebra::Vector3::z();
    let unit_weight = soil.density * (-scene.gravity_w()).dot(&n_base).max(0.0);
    let (z_s, b) = reference_sinkage(model, scene, soil);
    if let Some(w) = soil.plate_width_warning(b) {
        warnings.push(w);
    }
    // DESIGN.md §6.5: k_e must exceed the Bekker secant k z^(n−1) over the loading range
    let k = soil.bekker_k(b).max(soil.k_phi * 1e-3);
    let derived = 20.0 * soil.n.max(1.0) * k * z_s.max(1e-5).powf(soil.n - 1.0);
    let unloading_stiffness = match soil.unloading_stiffness {
        // The seed's purely plastic law: a literally infinite k_e cannot hold a load at rest in
        // discrete time — the reaction jumps from 0 to p_B at the plastic surface, so a body
        // resting on it chatters and ratchets down at a rate ∝ dt. `inf` takes the k_e → ∞
        // limit at 10× the default stiffness instead: loading is the seed's law to z/200 of
        // elastic offset, and a body at rest stays at rest.
        UnloadingStiffness::Infinite => {
            let k_e = 10.0 * derived;
            warnings.push(format!(
                "SCM: purely plastic soil (unloading_stiffness = inf) realised as k_e = {k_e:.3e} Pa/m \
                 (10 × 20 max(n, 1) k z_s^(n−1), reference sinkage z_s = {:.2} mm)",
                z_s * 1e3
            ));
            k_e
        }
        UnloadingStiffness::Value(v) => v,
        UnloadingStiffness::Derived => {
            warnings.push(format!(
                "SCM: unloading stiffness derived as k_e = {derived:.3e} Pa/m (20 max(n, 1) k z_s^(n−1), \
                 reference sinkage z_s = {:.2} mm)",
                z_s * 1e3
            ));
            derived
        }
    };
    let interfaces = objects
        .iter()
        .map(|o| {
            let (adhesion, friction) = match o.kind {
                // the cylinder through unresolved grousers shears soil on soil
                ObjectKind::Wheel(_) if o.homogenised => {
                    (Some(soil.cohesion), Some(soil.friction_angle))
                }
                ObjectKind::Wheel(w) => (
                    model.wheels[w].params.interface_adhesion,
                    model.wheels[w].params.interface_friction,
                ),
                _ => (None, None),
            };
            (
                adhesion.unwrap_or(soil.interface_adhesion),
                friction.unwrap_or(soil.interface_friction).tan(),
            )
        })
        .collect();
    Ok(ScmContact::new(
        grid,
        ScmConfig {
            soil: soil.clone(),
            options: scene.scm,
            spacing: grid_spacing,
            unloading_stiffness,
            interfaces,
            wheel_radius: objects
                .iter()
                .map(|o| match o.kind {
                    ObjectKind::Wheel(w) => Some(model.wheels[w].params.r_ref),
                    _ => None,
                })
                .collect(),
            wheel_width: objects
                .iter()
                .map(|o| match o.kind {
                    ObjectKind::Wheel(w) => Some(model.wheels[w].params.width),
                    _ => None,
                })
                .collect(),
            rankine: crate::contact::scm::side_wall::Rankine::new(soil, unit_weight),
        },
        objects.len(),
    ))
}
