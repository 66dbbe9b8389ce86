//! Aerodynamic drag and downforce, both proportional to the speed squared.

use savgs_config::vehicle::Aero;

/// Drag force on the car (world frame, opposing the velocity `v` of its
/// point of action) [N].
pub fn drag(a: &Aero, v: [f64; 3]) -> [f64; 3] {
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let k = -0.5 * a.air_density_kg_m3 * a.drag_area_m2 * speed;
    [k * v[0], k * v[1], k * v[2]]
}

/// Downforce at the front and rear axles (positive down) at forward speed `u` [N].
pub fn downforce(a: &Aero, u: f64) -> (f64, f64) {
    let f = 0.5 * a.air_density_kg_m3 * a.downforce_area_m2 * u * u;
    (f * a.downforce_front_fraction, f * (1.0 - a.downforce_front_fraction))
}
