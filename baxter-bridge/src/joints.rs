//! The arm's joints by name: Baxter publishes every joint it has (head, torso, both arms,
//! the grippers' fingers) in an order of its own, and takes commands by name.

use robot::baxter::Side;
use ros1::msgs::{AssemblyState, JointState};
use shm_types::robot_state;

/// The joints of one arm, s0 … w2, as the robot names them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ArmJoints {
    pub names: [String; 7],
}

/// What one robot joint state says of the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmState {
    pub positions: [f64; 7],
    pub velocities: [f64; 7],
}

impl ArmJoints {
    pub fn of(side: Side) -> ArmJoints {
        let side = side.name();
        ArmJoints { names: ["s0", "s1", "e0", "e1", "w0", "w1", "w2"].map(|j| format!("{side}_{j}")) }
    }

    /// The arm's positions and velocities in a robot joint state, found by name; an error
    /// names the joints missing or a position that is not a number. Velocities the robot
    /// leaves out count as 0.
    pub fn read(&self, js: &JointState) -> Result<ArmState, String> {
        let mut state = ArmState { positions: [0.0; 7], velocities: [0.0; 7] };
        let mut missing = Vec::new();
        for (k, name) in self.names.iter().enumerate() {
            match js.name.iter().position(|n| n == name) {
                Some(i) => {
                    let Some(&p) = js.position.get(i) else {
                        return Err(format!(
                            "{name} has no position ({} names, {} positions)",
                            js.name.len(),
                            js.position.len()
                        ));
                    };
                    if !p.is_finite() {
                        return Err(format!("{name}'s position is {p}"));
                    }
                    state.positions[k] = p;
                    state.velocities[k] = js.velocity.get(i).copied().filter(|v| v.is_finite()).unwrap_or(0.0);
                }
                None => missing.push(name.as_str()),
            }
        }
        if !missing.is_empty() {
            return Err(format!("the joint states lack {}", missing.join(", ")));
        }
        Ok(state)
    }
}

/// The robot's state as the pipeline's code: an e-stop first, then an error, then whether
/// it is enabled.
pub fn robot_state_of(s: &AssemblyState) -> u32 {
    if s.stopped {
        robot_state::STOPPED
    } else if s.error {
        robot_state::ERROR
    } else if !s.enabled {
        robot_state::DISABLED
    } else {
        robot_state::READY
    }
}

/// The robot's state for people, with the e-stop's source when it is stopped.
pub fn describe(s: &AssemblyState) -> String {
    let mut words = format!("enabled={} stopped={} error={}", s.enabled, s.stopped, s.error);
    if s.stopped {
        let source = match s.estop_source {
            AssemblyState::ESTOP_SOURCE_USER => "the e-stop button",
            AssemblyState::ESTOP_SOURCE_FAULT => "a joint fault",
            AssemblyState::ESTOP_SOURCE_BRAIN => "a lapse of the robot's heartbeat",
            _ => "an unknown source",
        };
        words.push_str(&format!(" (stopped by {source})"));
    }
    words
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A real Baxter's joint_states order: alphabetical, both arms, head, torso, fingers.
    fn baxter_order(right: [f64; 7]) -> JointState {
        let names = [
            "head_pan",
            "l_gripper_l_finger_joint",
            "l_gripper_r_finger_joint",
            "left_e0",
            "left_e1",
            "left_s0",
            "left_s1",
            "left_w0",
            "left_w1",
            "left_w2",
            "r_gripper_l_finger_joint",
            "r_gripper_r_finger_joint",
            "right_e0",
            "right_e1",
            "right_s0",
            "right_s1",
            "right_w0",
            "right_w1",
            "right_w2",
            "torso_t0",
        ];
        let mut position = vec![9.0; names.len()];
        for (k, j) in ["s0", "s1", "e0", "e1", "w0", "w1", "w2"].iter().enumerate() {
            let i = names.iter().position(|n| *n == format!("right_{j}")).unwrap();
            position[i] = right[k];
        }
        JointState {
            name: names.iter().map(|s| s.to_string()).collect(),
            velocity: vec![0.5; names.len()],
            position,
            ..Default::default()
        }
    }

    #[test]
    fn the_arm_is_read_by_name_from_the_robots_own_order() {
        let q = [0.1, -0.2, 0.3, 1.4, -0.5, 0.6, 0.7];
        let state = ArmJoints::of(Side::Right).read(&baxter_order(q)).unwrap();
        assert_eq!(state.positions, q);
        assert_eq!(state.velocities, [0.5; 7]);
        assert_eq!(ArmJoints::of(Side::Left).names[0], "left_s0");
    }

    #[test]
    fn missing_joints_and_nonsense_are_errors_that_name_them() {
        let mut js = baxter_order([0.0; 7]);
        js.name.retain(|n| !n.starts_with("right_w"));
        js.position.truncate(js.name.len());
        let e = ArmJoints::of(Side::Right).read(&js).unwrap_err();
        assert_eq!(e, "the joint states lack right_w0, right_w1, right_w2");
        let mut js = baxter_order([0.0; 7]);
        js.position[14] = f64::NAN;
        assert_eq!(ArmJoints::of(Side::Right).read(&js).unwrap_err(), "right_s0's position is NaN");
        let mut js = baxter_order([0.0; 7]);
        js.position.truncate(5);
        assert!(ArmJoints::of(Side::Right).read(&js).unwrap_err().contains("has no position"));
        // No velocities at all: zeros.
        let mut js = baxter_order([0.0; 7]);
        js.velocity.clear();
        assert_eq!(ArmJoints::of(Side::Right).read(&js).unwrap().velocities, [0.0; 7]);
    }

    #[test]
    fn an_estop_outranks_an_error_which_outranks_disabled() {
        let ready = AssemblyState { ready: true, enabled: true, ..Default::default() };
        assert_eq!(robot_state_of(&ready), robot_state::READY);
        assert_eq!(robot_state_of(&AssemblyState { enabled: false, ..ready.clone() }), robot_state::DISABLED);
        assert_eq!(robot_state_of(&AssemblyState { error: true, enabled: false, ..ready.clone() }), robot_state::ERROR);
        let stopped = AssemblyState { stopped: true, error: true, estop_source: 1, ..ready };
        assert_eq!(robot_state_of(&stopped), robot_state::STOPPED);
        assert!(describe(&stopped).contains("the e-stop button"), "{}", describe(&stopped));
    }
}
