//! The URDF loader on arbitrary text: a chain, its tip pose and Jacobian,
//! never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for (root, tip) in [
        (None, "yumi_link_7_r"),
        (Some("yumi_body"), "yumi_link_7_l"),
        (None, "base_link"),
    ] {
        if let Ok(chain) = taskstack::kinematics::inspect::inspect(text, root, tip, None) {
            let q = vec![0.3; chain.joints.len()];
            let _ = taskstack::kinematics::inspect::inspect(text, root, tip, Some(&q));
        }
    }
    let base = taskstack::kinematics::PlanarBase::new("base_link", 0.0, [1.0, 1.0, 1.0]);
    if let Ok(base) = base {
        let _ = taskstack::kinematics::WholeBody::from_urdf(
            text,
            base,
            "yumi_body",
            "yumi_link_7_l",
            "yumi_link_7_r",
        );
    }
});
