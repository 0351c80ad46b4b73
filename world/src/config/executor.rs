//! The executor's joint limits for the trajectory generator.

use serde::{Deserialize, Serialize};

use super::check::InvalidValue;

/// The executor's joint limits for the trajectory generator (Baxter's 7 joints, s0 … w2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecutorConfig {
    /// Velocity limits (rad/s) per joint; empty: the URDF's, times `velocity_scale`.
    pub velocity_limits: Vec<f64>,
    /// Fraction of the URDF's velocity limits used when `velocity_limits` is empty.
    pub velocity_scale: f64,
    /// Acceleration limits (rad/s²) per joint: 2.0, baxter_moveit_config's joint_limits.yaml.
    pub acceleration_limits: Vec<f64>,
    /// Jerk limits (rad/s³) per joint. Baxter publishes none; 10 rad/s³ reaches the full
    /// acceleration in 0.2 s, smooth at the 100 Hz command rate.
    pub jerk_limits: Vec<f64>,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            velocity_limits: Vec::new(),
            velocity_scale: 1.0,
            acceleration_limits: vec![2.0; 7],
            jerk_limits: vec![10.0; 7],
        }
    }
}

impl ExecutorConfig {
    /// Per joint (velocity, acceleration, jerk) limits, given the URDF's velocity limits.
    pub fn joint_limits(&self, urdf_velocity: &[f64; 7]) -> [[f64; 3]; 7] {
        std::array::from_fn(|k| {
            let v = self.velocity_limits.get(k).copied().unwrap_or(urdf_velocity[k] * self.velocity_scale);
            [v, self.acceleration_limits[k], self.jerk_limits[k]]
        })
    }

    pub fn validate(&self) -> Result<(), InvalidValue> {
        let lists = [
            ("executor.velocity_limits", &self.velocity_limits, true),
            ("executor.acceleration_limits", &self.acceleration_limits, false),
            ("executor.jerk_limits", &self.jerk_limits, false),
        ];
        for (key, list, may_be_empty) in lists {
            if !(list.len() == 7 || (may_be_empty && list.is_empty())) {
                let needs = if may_be_empty { "7 values (or none: the URDF's)" } else { "7 values" };
                return Err(InvalidValue::Length { key, len: list.len(), needs });
            }
            if let Some((index, v)) = list.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
                return Err(InvalidValue::Entry { key, index, value: v.to_string(), rule: "positive" });
            }
        }
        if !(self.velocity_scale > 0.0 && self.velocity_scale <= 1.0) {
            return Err(InvalidValue::Range {
                key: "executor.velocity_scale",
                value: self.velocity_scale,
                range: "in (0, 1]",
            });
        }
        Ok(())
    }
}
