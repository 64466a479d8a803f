//! MuJoCo scenes for hand plus object: the paper's and the six-direction success protocols, displacement, position-drive settling.

#[cfg(test)]
mod link_smoke {
    /// libmujoco from scripts/setup links and steps a free body under gravity.
    #[test]
    fn libmujoco_loads_and_steps() {
        let xml = r#"<mujoco><worldbody><body pos="0 0 1"><freejoint/><geom size="0.1"/></body></worldbody></mujoco>"#;
        let model = mujoco_rs::wrappers::MjModel::from_xml_string(xml).expect("model");
        let mut data = model.make_data();
        for _ in 0..100 { data.step(); }
        assert!(data.qpos()[2] < 1.0, "the body fell: z = {}", data.qpos()[2]);
    }
}
