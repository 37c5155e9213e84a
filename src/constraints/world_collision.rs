//! Collision avoidance with shapes known in the world (a table, a wall):
//! the damper of eq. (6) between a robot body and a fixed shape.

use crate::error::{Error, Result};
use crate::geometry::{Shape, distance};
use crate::kinematics::Configuration;
use crate::spatial::Vec3;
use crate::stack::{Constraint, Rows};

use super::self_collision::check_damper;
use super::shapes::{BodyId, RobotShapes};
use super::velocity_box::VelocityBox;
use super::witnesses::{NO_RATE, for_each_end};

/// For each active robot body `i` and each shape `o` fixed in the world,
/// with closest points `p_i` on the body and `p_o` on the shape, signed
/// distance `d` and unit normal `n` from `p_o` to `p_i` (all in `{w}`):
///
/// ```text
/// nᵀ J_i(p_i) q̇ ≥ −ε (d − d_s)
/// ```
///
/// with `J_i` the world point Jacobian (the base's columns too: the base
/// moves the body toward the shape as any joint does), and the same
/// damper on each end of a capsule body (its sphere) and each corner of a
/// box body within 5 cm of the closest distance: where the closest points
/// are not unique (a forearm level over a table), the one witness's rate
/// does not bound the others', and a body turning about it would bring its
/// other end in. Units `[m/s]`. A
/// pair whose row cannot bind inside the velocity limits adds no row: the
/// screening is exact; nor does a row without coefficients (nothing moves
/// the body along the normal, up to rounding).
///
/// For what the robot knows of its surroundings by other means than its
/// distance sensors: furniture in a map, the surface an object is picked
/// from, which the sensors are told to ignore while the hands work near
/// it. Bodies may be left out ([`WorldCollision::set_ignored`]): an object
/// the robot carries rests on the surface it is lifted from.
#[derive(Clone, Debug)]
pub struct WorldCollision {
    shapes: RobotShapes,
    gain: f64,
    safety_distance: f64,
    speeds: VelocityBox,
    obstacles: Vec<Shape>,
    ignored: Vec<BodyId>,
    placed: Vec<Shape>,
    row: Vec<f64>,
    nearest: Option<(BodyId, usize, f64)>,
}

impl WorldCollision {
    /// Dampers between `shapes` and the obstacles of
    /// [`WorldCollision::set_obstacles`] (none at first), gain ε `[1/s]`,
    /// safety distance d_s `[m]`, rows screened against the velocity
    /// limits `speeds`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a gain that is not finite and
    /// positive or a safety distance that is not finite and ≥ 0.
    pub fn new(shapes: RobotShapes, gain: f64, safety_distance: f64, speeds: VelocityBox) -> Result<Self> {
        check_damper(gain, safety_distance)?;
        Ok(WorldCollision {
            shapes,
            gain,
            safety_distance,
            speeds,
            obstacles: Vec::new(),
            ignored: Vec::new(),
            placed: Vec::new(),
            row: Vec::new(),
            nearest: None,
        })
    }

    /// Sets the shapes fixed in the world, in `{w}`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a shape with a non-finite number.
    pub fn set_obstacles(&mut self, obstacles: Vec<Shape>) -> Result<()> {
        if let Some(k) = obstacles.iter().position(|s| !s.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("world collision obstacle {k}"),
            });
        }
        self.obstacles = obstacles;
        Ok(())
    }

    /// The shapes fixed in the world.
    pub fn obstacles(&self) -> &[Shape] {
        &self.obstacles
    }

    /// Sets the bodies kept off no obstacle (an object the robot carries,
    /// which rests on the surface it is lifted from or set down on).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a body that is not one of the
    /// shapes'.
    pub fn set_ignored(&mut self, bodies: &[BodyId]) -> Result<()> {
        if let Some(b) = bodies.iter().find(|b| b.0 >= self.shapes.len()) {
            return Err(Error::InvalidParameter {
                name: "ignored bodies".into(),
                reason: format!("no body {} ({} bodies)", b.0, self.shapes.len()),
            });
        }
        self.ignored = bodies.to_vec();
        Ok(())
    }

    /// The bodies.
    pub fn shapes(&self) -> &RobotShapes {
        &self.shapes
    }

    /// The bodies (to switch the held object on and off).
    pub fn shapes_mut(&mut self) -> &mut RobotShapes {
        &mut self.shapes
    }

    /// The closest pair at the last fill: the body, the obstacle (index
    /// into [`WorldCollision::obstacles`]) and their signed distance `[m]`.
    pub fn nearest(&self) -> Option<(BodyId, usize, f64)> {
        self.nearest
    }
}

impl Constraint<Configuration> for WorldCollision {
    fn fill(&mut self, config: &Configuration, out: &mut Rows) -> Result<()> {
        let n = out.n();
        if config.nv() != n {
            return Err(Error::DimensionMismatch {
                what: "world collision rows".into(),
                expected: config.nv(),
                got: n,
            });
        }
        self.nearest = None;
        if self.obstacles.is_empty() {
            return Ok(());
        }
        self.shapes.in_world(config, &mut self.placed)?;
        let yaw_sc = self
            .speeds
            .base
            .as_ref()
            .map_or((0.0, 1.0), |(c, _)| config.q()[c.start + 2].sin_cos());
        self.row.resize(n, 0.0);
        for k in 0..self.shapes.len() {
            let body = self.shapes.body(BodyId(k));
            if !body.active || self.ignored.contains(&BodyId(k)) {
                continue;
            }
            let (frame, placed) = (body.frame, self.placed[k]);
            for o in 0..self.obstacles.len() {
                let obstacle = self.obstacles[o];
                let d = distance(&placed, &obstacle);
                if self.nearest.is_none_or(|(_, _, best)| d.distance < best) {
                    self.nearest = Some((BodyId(k), o, d.distance));
                }
                self.push_row(config, frame, d.point_a, d.normal, d.distance, yaw_sc, out)?;
                // The ends of a capsule, the corners of a box: where the
                // closest points are not unique (a capsule or a box edge
                // parallel to a face), the rate at the one witness says
                // nothing of the others.
                for_each_end(&placed, &obstacle, d.distance, d.point_a, |w| {
                    self.push_row(config, frame, w.on_body, w.normal, w.gap, yaw_sc, out)
                })?;
            }
        }
        Ok(())
    }
}

impl WorldCollision {
    /// The damper on the body point `point` (on `frame`, in `{w}`) at
    /// `gap` from an obstacle along `normal`, unless it cannot bind.
    #[allow(clippy::too_many_arguments)]
    fn push_row(
        &mut self,
        config: &Configuration,
        frame: crate::kinematics::FrameId,
        point: Vec3,
        normal: Vec3,
        gap: f64,
        yaw_sc: (f64, f64),
        out: &mut Rows,
    ) -> Result<()> {
        let bound = -self.gain * (gap - self.safety_distance);
        config.rate_world(frame, point, normal, &mut self.row)?;
        // A row without coefficients but rounding (nothing moves the body
        // along the normal: a planar base's chassis over a floor) tells the
        // solver nothing, and one inside the safety distance would ask for
        // a speed nothing gives.
        let rate = self.speeds.max_rate_at(&self.row, yaw_sc);
        if rate > NO_RATE && rate >= -bound {
            out.push(&self.row, bound, f64::INFINITY)?;
        }
        Ok(())
    }
}
