//! Unit tests of the URDF import.

use std::f64::consts::PI;

use super::frames::*;
use super::*;
use crate::located::{Located, Q};

const PLANAR2: &str = include_str!("../../tests/fixtures/urdf/planar2.urdf");

fn ok(text: &str) -> Vec<Joint> {
    match joints_from_urdf(text, 1, &[]) {
        Ok(j) => j,
        Err(d) => panic!("unexpected diagnostics: {d:#?}"),
    }
}

fn errs(text: &str) -> Vec<Diagnostic> {
    joints_from_urdf(text, 1, &[]).expect_err("expected diagnostics")
}

/// The one diagnostic whose message contains `needle`, checked for line,
/// column, source and a hint.
fn at(diags: &[Diagnostic], needle: &str, line: u32, col: u32) -> Diagnostic {
    let found: Vec<_> = diags
        .iter()
        .filter(|d| d.message.contains(needle))
        .collect();
    assert_eq!(
        found.len(),
        1,
        "one diagnostic with `{needle}` in {diags:#?}"
    );
    let d = found[0].clone();
    assert_eq!((d.loc.line, d.loc.col), (line, col), "position of {d:#?}");
    assert!(d.hint.is_some(), "hint missing: {d:#?}");
    d
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-12, "{a} != {b}");
}

fn si<K>(q: &Option<Q<K>>) -> f64 {
    q.as_ref().expect("value").si
}

#[test]
#[allow(clippy::approx_constant)] // the fixture's limits are ±1.5708 rad as written
fn planar_two_link_with_tool_merged() {
    let joints = ok(PLANAR2);
    assert_eq!(joints.len(), 2);
    let (shoulder, elbow) = (&joints[0], &joints[1]);

    assert_eq!(shoulder.name.value, "shoulder");
    assert!(shoulder.parent.is_none());
    assert_eq!(shoulder.kind.value, JointKind::Revolute);
    assert_eq!(shoulder.axis.value, [0.0, 1.0, 0.0]);
    let xyz = shoulder.origin.xyz.as_ref().unwrap();
    assert_eq!(xyz.map(|q| q.si), [0.0, 0.0, 0.5]);
    assert_eq!(shoulder.limits.value.map(|q| q.si), [-1.5708, 1.5708]);
    assert_eq!(shoulder.velocity_limit.unwrap().si, 1.0);
    assert!(shoulder.actuated);
    assert_eq!(shoulder.link.mass.si, 20.0);
    assert_eq!(shoulder.link.com.value.map(|q| q.si), [0.5, 0.0, 0.0]);
    assert_eq!(shoulder.link.inertia.value.iyy.si, 1.6667);
    // Values keep the location of their token in the URDF.
    let mass = shoulder.link.mass.loc;
    assert_eq!((mass.line, mass.col, mass.source), (21, 20, 1));
    let z = xyz[2].loc;
    assert_eq!((z.line, z.col, z.len), (13, 22, 3));
    assert!(xyz.iter().all(|q| q.written_dim.is_none()));

    assert_eq!(elbow.name.value, "elbow");
    assert_eq!(elbow.parent.as_ref().unwrap().value, "shoulder");
    assert_eq!(elbow.origin.xyz.unwrap().map(|q| q.si), [1.0, 0.0, 0.0]);
    assert_eq!(elbow.velocity_limit.unwrap().si, 1.2);

    // Forearm (12 kg, COM 0.4 m) + tool (2 kg at 0.8 + 0.05 m).
    let link = &elbow.link;
    close(link.mass.si, 14.0);
    let c = (12.0 * 0.4 + 2.0 * 0.85) / 14.0;
    let com = link.com.value.map(|q| q.si);
    close(com[0], c);
    close(com[1], 0.0);
    close(com[2], 0.0);
    let i = &link.inertia.value;
    let transfer = 12.0 * (0.4 - c).powi(2) + 2.0 * (0.85 - c).powi(2);
    close(i.ixx.si, 0.02 + 0.002);
    close(i.iyy.si, 0.64 + 0.003 + transfer);
    close(i.izz.si, 0.64 + 0.003 + transfer);
    close(si(&i.ixy), 0.0);
    close(si(&i.ixz), 0.0);
    close(si(&i.iyz), 0.0);
    // Merged values are located at the forearm's own inertial.
    assert_eq!(link.mass.loc.line, 37);
}

const ROTATED: &str = r#"<robot name="r">
  <link name="base"/>
  <joint name="a" type="continuous">
<parent link="base"/>
<child link="l1"/>
<axis xyz="0 0 1"/>
  </joint>
  <link name="l1">
<inertial>
  <mass value="1"/>
  <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
</inertial>
  </link>
  <joint name="f" type="fixed">
<parent link="l1"/>
<child link="l2"/>
<origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="l2">
<inertial>
  <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
  <mass value="3"/>
  <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
</inertial>
  </link>
  <joint name="b" type="prismatic">
<parent link="l2"/>
<child link="l3"/>
<origin xyz="0.5 0 0"/>
<axis xyz="0 0 1"/>
<limit lower="0" upper="0.3" effort="100" velocity="0"/>
  </joint>
  <link name="l3">
<inertial>
  <mass value="1"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
</inertial>
  </link>
</robot>"#;

#[test]
fn continuous_joint_and_rotated_fixed_frames() {
    let joints = ok(ROTATED);
    assert_eq!(joints.len(), 2);
    let (a, b) = (&joints[0], &joints[1]);

    // Continuous → revolute with ±π, no velocity limit.
    assert_eq!(a.kind.value, JointKind::Revolute);
    assert_eq!(a.limits.value.map(|q| q.si), [-PI, PI]);
    assert_eq!((a.limits.loc.line, a.limits.loc.col), (3, 25));
    assert!(a.velocity_limit.is_none());
    assert!(a.origin.xyz.is_none() && a.origin.rpy.is_none());

    // l2 (3 kg, COM (0.5, 0, 0) in l2 = (1, 0.5, 0) in l1; inertia frame
    // pitched 90° then the link yawed 90°: diag(1, 2, 3) → diag(2, 3, 1)).
    let link = &a.link;
    close(link.mass.si, 4.0);
    let com = link.com.value.map(|q| q.si);
    close(com[0], 0.75);
    close(com[1], 0.375);
    close(com[2], 0.0);
    let i = &link.inertia.value;
    close(i.ixx.si, 0.1 + 2.0 + 0.140625 + 0.046875);
    close(i.iyy.si, 0.1 + 3.0 + 0.5625 + 0.1875);
    close(i.izz.si, 0.1 + 1.0 + 0.703125 + 0.234375);
    close(si(&i.ixy), -0.375);
    close(si(&i.ixz), 0.0);
    close(si(&i.iyz), 0.0);

    // b's origin in l1: the fixed joint composed with b's own origin.
    assert_eq!(b.kind.value, JointKind::Prismatic);
    assert_eq!(b.parent.as_ref().unwrap().value, "a");
    let xyz = b.origin.xyz.unwrap().map(|q| q.si);
    close(xyz[0], 1.0);
    close(xyz[1], 0.5);
    close(xyz[2], 0.0);
    let rpy = b.origin.rpy.unwrap().map(|q| q.si);
    close(rpy[0], 0.0);
    close(rpy[1], 0.0);
    close(rpy[2], PI / 2.0);
    assert!(b.velocity_limit.is_none(), "velocity 0 means none");
    assert_eq!(b.limits.value.map(|q| q.si), [0.0, 0.3]);
    close(b.link.mass.si, 1.0);
}

#[test]
fn rpy_round_trip() {
    for rpy in [
        [0.1, -0.7, 2.5],
        [-3.0, 1.2, -0.4],
        [0.0, PI / 2.0, 0.3],
        [0.0, -PI / 2.0, -1.0],
    ] {
        let back = matrix_to_rpy(&rpy_to_matrix(rpy));
        let (a, b) = (rpy_to_matrix(rpy), rpy_to_matrix(back));
        for i in 0..3 {
            for j in 0..3 {
                assert!((a[i][j] - b[i][j]).abs() < 1e-9, "{rpy:?} -> {back:?}");
            }
        }
    }
    // Yaw 90° turns x into y (URDF convention).
    let r = rpy_to_matrix([0.0, 0.0, PI / 2.0]);
    let x = mul_vec(&r, [1.0, 0.0, 0.0]);
    close(x[0], 0.0);
    close(x[1], 1.0);
}

#[test]
fn passive_joints_are_not_actuated() {
    let joints = joints_from_urdf(PLANAR2, 1, &["elbow".to_string()]).unwrap();
    assert!(joints[0].actuated);
    assert!(!joints[1].actuated);
}

#[test]
fn xml_syntax_error() {
    let d = errs("<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n");
    assert_eq!(d.len(), 1);
    at(&d, "XML syntax error", 3, 1);
    assert_eq!(d[0].source, 1);
}

#[test]
fn root_must_be_robot() {
    let d = errs("<?xml version=\"1.0\"?>\n<sdf version=\"1.6\">\n</sdf>\n");
    at(&d, "root element is `<sdf>`", 2, 1);
    assert_eq!(d[0].loc.len, 4);
}

/// A valid one-joint URDF with `joint` spliced in as line 3.
fn with_joint(joint: &str) -> String {
    format!(
        "<robot name=\"r\">\n  <link name=\"base\"/>\n{joint}\n  <link name=\"arm\">\n    <inertial>\n      <mass value=\"1\"/>\n      <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>\n    </inertial>\n  </link>\n</robot>\n"
    )
}

const LIMIT: &str = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";

#[test]
fn joint_missing_name_type_parent_child() {
    let d = errs(&with_joint(&format!(
        "  <joint type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint>"
    )));
    at(&d, "has no `name`", 3, 3);

    let d = errs(&with_joint(
        "  <joint name=\"j\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
    ));
    at(&d, "has no `type`", 3, 3);

    let d = errs(&with_joint(&format!(
        "  <joint name=\"j\" type=\"revolute\"><child link=\"arm\"/>{LIMIT}</joint>"
    )));
    at(&d, "has no `<parent>`", 3, 3);

    let d = errs(&with_joint(&format!(
        "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/>{LIMIT}</joint>"
    )));
    at(&d, "has no `<child>`", 3, 3);

    let d = errs(&with_joint(&format!(
        "  <joint name=\"j\" type=\"revolute\"><parent/><child link=\"arm\"/>{LIMIT}</joint>"
    )));
    at(&d, "`<parent>` of joint `j` has no `link`", 3, 35);
}

#[test]
fn unknown_and_unsupported_joint_types() {
    let d = errs(&with_joint(
        "  <joint name=\"j\" type=\"revolut\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
    ));
    let e = at(&d, "unknown joint type `revolut`", 3, 25);
    assert!(e.hint.unwrap().contains("did you mean `revolute`"));

    let d = errs(&with_joint(
        "  <joint name=\"j\" type=\"floating\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
    ));
    let e = at(&d, "`floating` joints are not supported", 3, 25);
    assert!(
        e.hint
            .unwrap()
            .contains("revolute, continuous, prismatic and fixed")
    );
}

#[test]
fn undeclared_links() {
    let d = errs(&with_joint(&format!(
        "  <joint name=\"j\" type=\"revolute\"><parent link=\"bas\"/><child link=\"forearm\"/>{LIMIT}</joint>"
    )));
    let e = at(&d, "parent link `bas` of joint `j` is not declared", 3, 49);
    assert!(e.hint.unwrap().contains("did you mean `base`"));
    at(
        &d,
        "child link `forearm` of joint `j` is not declared",
        3,
        68,
    );
}

#[test]
fn missing_limit_on_revolute() {
    let d = errs(&with_joint(
        "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
    ));
    at(&d, "revolute joint `j` has no `<limit>`", 3, 3);

    let d = errs(&with_joint(
        "  <joint name=\"j\" type=\"prismatic\"><parent link=\"base\"/><child link=\"arm\"/><limit upper=\"1\"/></joint>",
    ));
    at(&d, "has no `lower`", 3, 76);
}

const TREE_HEAD: &str = "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n";

#[test]
fn link_with_two_parents() {
    let text = format!(
        "{TREE_HEAD}  <link name=\"b\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"base\"/><child link=\"b\"/></joint>\n  <joint name=\"j2\" type=\"continuous\"><parent link=\"base\"/><child link=\"a\"/></joint>\n  <joint name=\"j3\" type=\"continuous\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>\n"
    );
    let d = errs(&text);
    at(&d, "link `a` has two parent joints, `j2` and `j3`", 7, 69);
}

#[test]
fn more_than_one_root() {
    let text = format!(
        "{TREE_HEAD}  <link name=\"stray\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"a\"/></joint>\n</robot>\n"
    );
    let d = errs(&text);
    let e = at(
        &d,
        "link `stray` is not connected to the tree rooted at `base`",
        4,
        3,
    );
    assert_eq!(e.path, "link[stray]");
}

#[test]
fn joint_loop() {
    let text = format!(
        "{TREE_HEAD}  <link name=\"b\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n  <joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>\n"
    );
    let d = errs(&text);
    at(&d, "`j1` is part of a loop", 5, 3);
    at(&d, "`j2` is part of a loop", 6, 3);
}

#[test]
fn malformed_numbers() {
    let d = errs(&with_joint(&format!(
        "  <joint name=\"j\" type=\"revolute\"><origin xyz=\"0 0\" rpy=\"0 x 0\"/><axis xyz=\"0 1 0 0\"/><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint>"
    )));
    at(&d, "`xyz` needs 3 numbers, found 2 in `0 0`", 3, 48);
    at(&d, "`x` in `rpy` is not a number", 3, 60);
    at(&d, "found 4 in `0 1 0 0`", 3, 77);

    let text = "<robot name=\"r\">\n  <link name=\"arm\">\n    <inertial>\n      <mass value=\"heavy\"/>\n      <inertia ixx=\"1,0\" ixy=\"0\" ixz=\"0\" iyy=\"${i}\" iyz=\"0\" izz=\"1\"/>\n    </inertial>\n  </link>\n</robot>\n";
    let d = errs(text);
    at(&d, "`heavy` in `value` is not a number", 4, 20);
    at(&d, "`1,0` in `ixx` is not a number", 5, 21);
    let e = at(&d, "`${i}` in `iyy` is not a number", 5, 47);
    assert!(e.hint.unwrap().contains("xacro"));
    assert_eq!(d.len(), 3);
}

#[test]
fn all_problems_are_reported_together() {
    let text = "<robot name=\"r\">\n  <link name=\"base\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/><origin xyz=\"0 0 q\"/></joint>\n  <link name=\"arm\"><inertial><mass value=\"-\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n  <link name=\"hand\"/>\n  <joint name=\"k\" type=\"continuous\"><parent link=\"arm\"/><child link=\"hand\"/></joint>\n</robot>\n";
    let d = errs(text);
    at(&d, "`q` in `xyz`", 3, 94);
    at(&d, "`-` in `value`", 4, 43);
    at(&d, "link `hand`, moved by joint `k`, has no mass", 5, 3);
    assert_eq!(d.len(), 3, "no follow-up error for `arm`: {d:#?}");
}

#[test]
fn missing_inertia_attribute() {
    let text = "<robot name=\"r\">\n  <link name=\"arm\">\n    <inertial>\n      <mass value=\"1\"/>\n      <inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/>\n    </inertial>\n  </link>\n</robot>\n";
    let d = errs(text);
    at(&d, "has no `ixy`", 5, 7);
    assert_eq!(d.len(), 3);
}

#[test]
fn moving_link_without_mass() {
    let text = "<robot name=\"r\">\n  <link name=\"base\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n  <link name=\"arm\"/>\n</robot>\n";
    let d = errs(text);
    at(&d, "link `arm`, moved by joint `j`, has no mass", 4, 3);
}

#[test]
fn fixed_joints_to_the_root_are_composed() {
    let text = "<robot name=\"r\">\n  <link name=\"world\"/>\n  <link name=\"base\"/>\n  <joint name=\"mount\" type=\"fixed\"><parent link=\"world\"/><child link=\"base\"/><origin xyz=\"0 0 1\"/></joint>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/><origin xyz=\"0.5 0 0\"/></joint>\n  <link name=\"arm\"><inertial><mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n</robot>\n";
    let joints = ok(text);
    assert_eq!(joints.len(), 1);
    assert!(joints[0].parent.is_none());
    assert_eq!(joints[0].origin.xyz.unwrap().map(|q| q.si), [0.5, 0.0, 1.0]);
    assert_eq!(joints[0].axis.value, [1.0, 0.0, 0.0]);
    assert_eq!(joints[0].link.com.value.map(|q| q.si), [0.0; 3]);
}

struct Files(&'static str, Result<String, String>);

impl FileReader for Files {
    fn read(&self, path: &str) -> Result<String, String> {
        assert_eq!(path, self.0);
        self.1.clone()
    }
}

fn yaml_loc(line: u32, col: u32) -> Loc {
    Loc {
        line,
        col,
        offset: 0,
        len: 1,
        source: 0,
    }
}

fn urdf_source(passive: &[(&str, Loc)]) -> UrdfSource {
    UrdfSource {
        file: Located {
            value: "arm.urdf".into(),
            loc: yaml_loc(4, 9),
        },
        passive: passive
            .iter()
            .map(|(n, l)| Located {
                value: n.to_string(),
                loc: *l,
            })
            .collect(),
        joints: Default::default(),
    }
}

#[test]
fn load_registers_the_source() {
    let mut sources = Sources::new("spec.yaml", "name: x\n");
    let files = Files("arm.urdf", Ok(PLANAR2.to_string()));
    let joints = load(&urdf_source(&[]), &mut sources, &files).unwrap();
    assert_eq!(sources.files.len(), 2);
    assert_eq!(sources.files[1].0, "arm.urdf");
    assert_eq!(joints[0].name.loc.source, 1);
    assert_eq!(joints.len(), 2);
}

#[test]
fn passive_names_must_be_moving_joints() {
    let mut sources = Sources::new("spec.yaml", "name: x\n");
    let files = Files("arm.urdf", Ok(PLANAR2.to_string()));
    let source = urdf_source(&[
        ("elbow", yaml_loc(5, 14)),
        ("elbo", yaml_loc(5, 21)),
        ("tool_mount", yaml_loc(5, 27)),
    ]);
    let d = load(&source, &mut sources, &files).unwrap_err();
    assert_eq!(d.len(), 2);
    let e = at(&d, "the URDF has no joint `elbo`", 5, 21);
    assert_eq!((e.source, e.path.as_str()), (0, "urdf.passive[1]"));
    assert!(e.hint.unwrap().contains("did you mean `elbow`"));
    let e = at(&d, "`tool_mount` is a fixed joint", 5, 27);
    assert_eq!(e.source, 0);
}

#[test]
fn unreadable_file() {
    let mut sources = Sources::new("spec.yaml", "name: x\n");
    let files = Files("arm.urdf", Err("No such file or directory".into()));
    let d = load(&urdf_source(&[]), &mut sources, &files).unwrap_err();
    let e = at(&d, "cannot read the URDF file `arm.urdf`", 4, 9);
    assert_eq!(e.source, 0);
    assert!(e.hint.unwrap().contains("relative to the spec file"));
    assert_eq!(sources.files.len(), 1);
}

#[test]
fn errors_in_the_urdf_are_located_in_its_source() {
    let mut sources = Sources::new("spec.yaml", "name: x\n");
    let files = Files("arm.urdf", Ok("<robot>\n<joint/>\n</robot>".into()));
    let d = load(&urdf_source(&[]), &mut sources, &files).unwrap_err();
    assert!(d.iter().all(|d| d.source == 1 && d.loc.source == 1));
    at(&d, "has no `name`", 2, 1);
}

#[test]
fn xacro_is_refused() {
    let text = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <xacro:property name=\"l\" value=\"1\"/>\n</robot>\n";
    let d = errs(text);
    at(&d, "xacro macros", 2, 3);
}

#[test]
fn duplicate_names() {
    let text = format!(
        "{TREE_HEAD}  <link name=\"a\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"a\"/></joint>\n</robot>\n"
    );
    let d = errs(&text);
    at(&d, "link `a` is declared twice", 4, 15);
}
