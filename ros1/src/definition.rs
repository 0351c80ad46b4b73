//! Message definitions: the `.msg` files shipped in `msg/` (see `msg/README.md`), and what
//! ROS 1 derives from them: the MD5 sum a publisher and a subscriber must agree on, and the
//! full definition a connection header carries. The rules are genmsg's: comments and
//! blank lines do not count, constants come first as `type NAME=value`, and a field of a
//! message type counts as that type's own MD5 sum.

/// The definitions this crate ships, by full type name.
const SHIPPED: &[(&str, &str)] = &[
    ("std_msgs/Bool", include_str!("../msg/std_msgs/Bool.msg")),
    ("std_msgs/Header", include_str!("../msg/std_msgs/Header.msg")),
    ("sensor_msgs/JointState", include_str!("../msg/sensor_msgs/JointState.msg")),
    ("baxter_core_msgs/JointCommand", include_str!("../msg/baxter_core_msgs/JointCommand.msg")),
    ("baxter_core_msgs/AssemblyState", include_str!("../msg/baxter_core_msgs/AssemblyState.msg")),
    ("baxter_core_msgs/EndEffectorCommand", include_str!("../msg/baxter_core_msgs/EndEffectorCommand.msg")),
    ("baxter_core_msgs/EndEffectorState", include_str!("../msg/baxter_core_msgs/EndEffectorState.msg")),
];

const BUILTIN: &[&str] = &[
    "bool", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32", "float64", "string",
    "time", "duration", "byte", "char",
];

/// A definition that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DefinitionError {
    #[error("no definition of {0} is shipped (msg/)")]
    Unknown(String),
    #[error("{type_name} line {line}: {message}")]
    Syntax { type_name: String, line: usize, message: String },
}

/// One line of a definition that counts.
#[derive(Clone, Debug, PartialEq)]
enum Line {
    Constant { ty: String, name: String, value: String },
    Field { ty: String, name: String },
}

/// The text of a shipped definition.
pub fn text(type_name: &str) -> Result<&'static str, DefinitionError> {
    SHIPPED.iter().find(|(n, _)| *n == type_name).map(|(_, t)| *t).ok_or(DefinitionError::Unknown(type_name.into()))
}

fn parse(type_name: &str, text: &str) -> Result<Vec<Line>, DefinitionError> {
    let mut lines = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let syntax = |message: &str| DefinitionError::Syntax {
            type_name: type_name.into(),
            line: k + 1,
            message: message.into(),
        };
        let clean = raw.split('#').next().unwrap_or("").trim();
        if clean.is_empty() {
            continue;
        }
        let (ty, rest) = clean.split_once(char::is_whitespace).ok_or_else(|| syntax("a type without a name"))?;
        if clean.contains('=') {
            // A string constant's value is the rest of the line, '#' and all.
            let rest =
                if ty == "string" { raw.trim().split_once(char::is_whitespace).map_or("", |(_, r)| r) } else { rest };
            let (name, value) = rest.split_once('=').ok_or_else(|| syntax("a constant without '='"))?;
            lines.push(Line::Constant { ty: ty.into(), name: name.trim().into(), value: value.trim().into() });
        } else {
            let mut words = rest.split_whitespace();
            let name = words.next().ok_or_else(|| syntax("a type without a name"))?;
            if words.next().is_some() {
                return Err(syntax("more than a type and a name"));
            }
            lines.push(Line::Field { ty: ty.into(), name: name.into() });
        }
    }
    Ok(lines)
}

/// The full name of a field's message type, or None for a built-in type.
fn message_type(field_type: &str, package: &str) -> Option<String> {
    let bare = field_type.split('[').next().unwrap_or(field_type);
    if BUILTIN.contains(&bare) {
        None
    } else if bare == "Header" {
        Some("std_msgs/Header".into())
    } else if bare.contains('/') {
        Some(bare.into())
    } else {
        Some(format!("{package}/{bare}"))
    }
}

/// The text whose MD5 is the type's sum (genmsg's `compute_md5_text`).
pub fn md5_text(type_name: &str) -> Result<String, DefinitionError> {
    let package = type_name.split('/').next().unwrap_or("");
    let lines = parse(type_name, text(type_name)?)?;
    let mut out = Vec::new();
    for line in &lines {
        if let Line::Constant { ty, name, value } = line {
            out.push(format!("{ty} {name}={value}"));
        }
    }
    for line in &lines {
        if let Line::Field { ty, name } = line {
            match message_type(ty, package) {
                None => out.push(format!("{ty} {name}")),
                Some(sub) => out.push(format!("{} {name}", md5sum(&sub)?)),
            }
        }
    }
    Ok(out.join("\n"))
}

/// The type's MD5 sum, as connection headers carry it.
pub fn md5sum(type_name: &str) -> Result<String, DefinitionError> {
    Ok(crate::md5::hex(md5_text(type_name)?.as_bytes()))
}

/// The definition with every message type it uses appended, as a connection header's
/// `message_definition` carries it (and as genpy's `_full_text` reads).
pub fn full_text(type_name: &str) -> Result<String, DefinitionError> {
    let mut seen = vec![type_name.to_string()];
    let mut k = 0;
    while k < seen.len() {
        let package = seen[k].split('/').next().unwrap_or("").to_string();
        for line in parse(&seen[k], text(&seen[k])?)? {
            if let Line::Field { ty, .. } = line {
                if let Some(sub) = message_type(&ty, &package).filter(|s| !seen.contains(s)) {
                    seen.push(sub);
                }
            }
        }
        k += 1;
    }
    let mut out = text(type_name)?.to_string();
    for dependency in &seen[1..] {
        out.push_str(&format!("\n{}\nMSG: {dependency}\n{}", "=".repeat(80), text(dependency)?));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sums genmsg (Debian's python3-genmsg 0.6) computes from the same files.
    #[test]
    fn sums_equal_genmsg_for_every_shipped_type() {
        let expected = [
            ("std_msgs/Bool", "8b94c1b53db61fb6aed406028ad6332a"),
            ("std_msgs/Header", "2176decaecbce78abc3b96ef049fabed"),
            ("sensor_msgs/JointState", "3066dcd76a6cfaef579bd0f34173e9fd"),
            ("baxter_core_msgs/JointCommand", "19bfec8434dd568ab3c633d187c36f2e"),
            ("baxter_core_msgs/AssemblyState", "356d9dd237ce73b2667da9235f541933"),
            ("baxter_core_msgs/EndEffectorCommand", "c003234e90416f2ca02ac7837c42cbb7"),
            ("baxter_core_msgs/EndEffectorState", "ade777f069d738595bc19e246b8ec7a0"),
        ];
        for (name, sum) in expected {
            assert_eq!(md5sum(name).unwrap(), sum, "{name}: {:?}", md5_text(name));
        }
    }

    #[test]
    fn constants_come_first_and_a_nested_type_counts_as_its_sum() {
        assert_eq!(
            md5_text("baxter_core_msgs/JointCommand").unwrap(),
            "int32 POSITION_MODE=1\nint32 VELOCITY_MODE=2\nint32 TORQUE_MODE=3\nint32 RAW_POSITION_MODE=4\n\
             int32 mode\nfloat64[] command\nstring[] names"
        );
        let joint_state = md5_text("sensor_msgs/JointState").unwrap();
        assert!(joint_state.starts_with("2176decaecbce78abc3b96ef049fabed header\n"), "{joint_state}");
    }

    #[test]
    fn the_full_text_appends_the_header() {
        let full = full_text("sensor_msgs/JointState").unwrap();
        assert!(full.contains(&format!("{}\nMSG: std_msgs/Header\n", "=".repeat(80))), "{full}");
        assert_eq!(full_text("std_msgs/Bool").unwrap(), "bool data");
    }

    #[test]
    fn errors_name_the_type_and_the_line() {
        assert_eq!(md5sum("std_msgs/String"), Err(DefinitionError::Unknown("std_msgs/String".into())));
        let bad = parse("x/Y", "int32 a\nfloat64\n").unwrap_err();
        assert_eq!(bad.to_string(), "x/Y line 2: a type without a name");
        assert!(parse("x/Y", "int32 a b\n").is_err());
    }
}
