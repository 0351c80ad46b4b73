//! The electric gripper: calibrated once, then closed or opened when the executor's
//! gripper code changes (closed is the pushing finger and the grasp, open the approach).

use ros1::msgs::EndEffectorCommand;
use shm_types::gripper;

pub struct Gripper {
    /// The end effector's id, from its state (a command to another id is ignored).
    id: u32,
    sequence: u32,
    last: Option<u32>,
}

impl Gripper {
    pub fn new(id: u32) -> Gripper {
        Gripper { id, sequence: 0, last: None }
    }

    fn command(&mut self, command: &str) -> EndEffectorCommand {
        self.sequence += 1;
        EndEffectorCommand {
            id: self.id,
            command: command.into(),
            args: String::new(),
            sender: "phim".into(),
            sequence: self.sequence,
        }
    }

    pub fn calibrate(&mut self) -> EndEffectorCommand {
        self.command(EndEffectorCommand::CMD_CALIBRATE)
    }

    /// The command the executor's gripper `code` asks for, when it differs from the last.
    pub fn follow(&mut self, code: u32) -> Option<EndEffectorCommand> {
        if self.last == Some(code) {
            return None;
        }
        self.last = Some(code);
        let command =
            if code == gripper::OPEN { EndEffectorCommand::CMD_RELEASE } else { EndEffectorCommand::CMD_GRIP };
        Some(self.command(command))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_goes_out_when_the_code_changes_with_a_rising_sequence() {
        let mut g = Gripper::new(65538);
        assert_eq!(g.calibrate().command, "calibrate");
        let first = g.follow(gripper::CLOSED).unwrap();
        assert_eq!(
            (first.id, first.command.as_str(), first.sender.as_str(), first.sequence),
            (65538, "grip", "phim", 2)
        );
        assert_eq!(g.follow(gripper::CLOSED), None);
        assert_eq!(g.follow(gripper::OPEN).unwrap().command, "release");
        assert_eq!(g.follow(gripper::CLOSED).unwrap().sequence, 4);
    }
}
