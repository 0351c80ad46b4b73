//! The messages the Baxter bridge speaks, field for field as their definitions in `msg/`
//! list them.

use crate::wire::{put, DecodeError, Message, Reader, Time};

/// std_msgs/Bool.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bool {
    pub data: bool,
}

impl Message for Bool {
    const TYPE: &'static str = "std_msgs/Bool";
    fn encode(&self, out: &mut Vec<u8>) {
        put::bool(out, self.data);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(Bool { data: r.bool("data")? })
    }
}

/// std_msgs/Header.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    pub seq: u32,
    pub stamp: Time,
    pub frame_id: String,
}

impl Header {
    fn encode(&self, out: &mut Vec<u8>) {
        put::u32(out, self.seq);
        put::time(out, self.stamp);
        put::string(out, &self.frame_id);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(Header { seq: r.u32("header.seq")?, stamp: r.time("header.stamp")?, frame_id: r.string("header.frame_id")? })
    }
}

/// sensor_msgs/JointState.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

impl Message for JointState {
    const TYPE: &'static str = "sensor_msgs/JointState";
    fn encode(&self, out: &mut Vec<u8>) {
        self.header.encode(out);
        put::strings(out, &self.name);
        put::f64s(out, &self.position);
        put::f64s(out, &self.velocity);
        put::f64s(out, &self.effort);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(JointState {
            header: Header::decode(r)?,
            name: r.strings("name")?,
            position: r.f64s("position")?,
            velocity: r.f64s("velocity")?,
            effort: r.f64s("effort")?,
        })
    }
}

/// baxter_core_msgs/JointCommand: one command to one limb.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointCommand {
    pub mode: i32,
    pub command: Vec<f64>,
    pub names: Vec<String>,
}

impl JointCommand {
    /// Positions through the robot's safety layer (it smooths and limits them).
    pub const POSITION_MODE: i32 = 1;
    pub const VELOCITY_MODE: i32 = 2;
    pub const TORQUE_MODE: i32 = 3;
    /// Positions straight to the joint controllers: no smoothing, no collision avoidance.
    pub const RAW_POSITION_MODE: i32 = 4;
}

impl Message for JointCommand {
    const TYPE: &'static str = "baxter_core_msgs/JointCommand";
    fn encode(&self, out: &mut Vec<u8>) {
        put::i32(out, self.mode);
        put::f64s(out, &self.command);
        put::strings(out, &self.names);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(JointCommand { mode: r.i32("mode")?, command: r.f64s("command")?, names: r.strings("names")? })
    }
}

/// baxter_core_msgs/AssemblyState: whether the robot is enabled, e-stopped, in error.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AssemblyState {
    pub ready: bool,
    pub enabled: bool,
    pub stopped: bool,
    pub error: bool,
    pub estop_button: u8,
    pub estop_source: u8,
}

impl AssemblyState {
    pub const ESTOP_BUTTON_PRESSED: u8 = 1;
    pub const ESTOP_SOURCE_USER: u8 = 1;
    pub const ESTOP_SOURCE_FAULT: u8 = 3;
    pub const ESTOP_SOURCE_BRAIN: u8 = 4;
}

impl Message for AssemblyState {
    const TYPE: &'static str = "baxter_core_msgs/AssemblyState";
    fn encode(&self, out: &mut Vec<u8>) {
        for b in [self.ready, self.enabled, self.stopped, self.error] {
            put::bool(out, b);
        }
        put::u8(out, self.estop_button);
        put::u8(out, self.estop_source);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(AssemblyState {
            ready: r.bool("ready")?,
            enabled: r.bool("enabled")?,
            stopped: r.bool("stopped")?,
            error: r.bool("error")?,
            estop_button: r.u8("estop_button")?,
            estop_source: r.u8("estop_source")?,
        })
    }
}

/// baxter_core_msgs/EndEffectorCommand: calibrate, grip, release, …
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EndEffectorCommand {
    pub id: u32,
    pub command: String,
    pub args: String,
    pub sender: String,
    pub sequence: u32,
}

impl EndEffectorCommand {
    pub const CMD_CALIBRATE: &'static str = "calibrate";
    pub const CMD_GRIP: &'static str = "grip";
    pub const CMD_RELEASE: &'static str = "release";
}

impl Message for EndEffectorCommand {
    const TYPE: &'static str = "baxter_core_msgs/EndEffectorCommand";
    fn encode(&self, out: &mut Vec<u8>) {
        put::u32(out, self.id);
        put::string(out, &self.command);
        put::string(out, &self.args);
        put::string(out, &self.sender);
        put::u32(out, self.sequence);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(EndEffectorCommand {
            id: r.u32("id")?,
            command: r.string("command")?,
            args: r.string("args")?,
            sender: r.string("sender")?,
            sequence: r.u32("sequence")?,
        })
    }
}

/// baxter_core_msgs/EndEffectorState: the gripper's id, calibration and grip. The
/// tristate fields are 0 false, 1 true, 2 unknown.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EndEffectorState {
    pub timestamp: Time,
    pub id: u32,
    pub enabled: u8,
    pub calibrated: u8,
    pub ready: u8,
    pub moving: u8,
    pub gripping: u8,
    pub missed: u8,
    pub error: u8,
    pub reverse: u8,
    pub position: f32,
    pub force: f32,
    pub state: String,
    pub command: String,
    pub command_sender: String,
    pub command_sequence: u32,
}

impl EndEffectorState {
    pub const STATE_TRUE: u8 = 1;
}

impl Message for EndEffectorState {
    const TYPE: &'static str = "baxter_core_msgs/EndEffectorState";
    fn encode(&self, out: &mut Vec<u8>) {
        put::time(out, self.timestamp);
        put::u32(out, self.id);
        for b in [self.enabled, self.calibrated, self.ready, self.moving, self.gripping, self.missed, self.error] {
            put::u8(out, b);
        }
        put::u8(out, self.reverse);
        put::f32(out, self.position);
        put::f32(out, self.force);
        put::string(out, &self.state);
        put::string(out, &self.command);
        put::string(out, &self.command_sender);
        put::u32(out, self.command_sequence);
    }
    fn decode(r: &mut Reader) -> Result<Self, DecodeError> {
        Ok(EndEffectorState {
            timestamp: r.time("timestamp")?,
            id: r.u32("id")?,
            enabled: r.u8("enabled")?,
            calibrated: r.u8("calibrated")?,
            ready: r.u8("ready")?,
            moving: r.u8("moving")?,
            gripping: r.u8("gripping")?,
            missed: r.u8("missed")?,
            error: r.u8("error")?,
            reverse: r.u8("reverse")?,
            position: r.f32("position")?,
            force: r.f32("force")?,
            state: r.string("state")?,
            command: r.string("command")?,
            command_sender: r.string("command_sender")?,
            command_sequence: r.u32("command_sequence")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{decode, encode};

    #[test]
    fn a_joint_command_is_laid_out_as_ros_lays_it_out() {
        let c = JointCommand { mode: 1, command: vec![0.5], names: vec!["right_s0".into()] };
        let bytes = encode(&c);
        let mut expected = vec![1, 0, 0, 0, 1, 0, 0, 0];
        expected.extend_from_slice(&0.5f64.to_le_bytes());
        expected.extend_from_slice(&[1, 0, 0, 0, 8, 0, 0, 0]);
        expected.extend_from_slice(b"right_s0");
        assert_eq!(bytes, expected);
        assert_eq!(decode::<JointCommand>(&bytes), Ok(c));
    }

    #[test]
    fn every_message_round_trips() {
        let js = JointState {
            header: Header { seq: 7, stamp: Time { secs: 3, nsecs: 9 }, frame_id: "base".into() },
            name: vec!["a".into(), "b".into()],
            position: vec![0.1, -0.2],
            velocity: vec![],
            effort: vec![1.0, 2.0],
        };
        assert_eq!(decode::<JointState>(&encode(&js)), Ok(js));
        let s =
            AssemblyState { ready: true, enabled: true, stopped: false, error: true, estop_button: 2, estop_source: 4 };
        assert_eq!(decode::<AssemblyState>(&encode(&s)), Ok(s));
        let e =
            EndEffectorState { id: 65538, calibrated: 1, position: 100.0, state: "{}".into(), ..Default::default() };
        assert_eq!(decode::<EndEffectorState>(&encode(&e)), Ok(e));
        let g = EndEffectorCommand {
            id: 65538,
            command: "grip".into(),
            sender: "phim".into(),
            sequence: 3,
            ..Default::default()
        };
        assert_eq!(decode::<EndEffectorCommand>(&encode(&g)), Ok(g));
        assert_eq!(decode::<Bool>(&[1]), Ok(Bool { data: true }));
    }

    #[test]
    fn a_truncated_or_overlong_frame_is_an_error_naming_the_field() {
        let bytes = encode(&JointCommand { mode: 1, command: vec![0.5, 0.6], names: vec!["x".into()] });
        let short = decode::<JointCommand>(&bytes[..bytes.len() - 1]).unwrap_err();
        assert_eq!(short.type_name, "baxter_core_msgs/JointCommand");
        assert!(short.message.starts_with("names"), "{short}");
        let long = decode::<Bool>(&[1, 0]).unwrap_err();
        assert!(long.to_string().contains("1 bytes after the message"), "{long}");
        // A length prefix of 2^32 - 1 is refused before anything is allocated.
        let huge = decode::<JointCommand>(&[1, 0, 0, 0, 255, 255, 255, 255]).unwrap_err();
        assert!(huge.message.contains("exceeds the frame"), "{huge}");
    }
}
