//! With `CI` set, a test that needs a shared model fails instead of skipping when the model is
//! missing (its own binary: the only test here touches the environment).

#[test]
fn a_missing_shared_model_fails_under_ci_and_is_skipped_otherwise() {
    // SAFETY: the only test of this binary; nothing else reads the environment meanwhile.
    unsafe { std::env::remove_var("CI") };
    assert!(penumbra_scene::shared_models::for_test("no-such-model.obj").is_none());
    unsafe { std::env::set_var("CI", "1") };
    let r =
        std::panic::catch_unwind(|| penumbra_scene::shared_models::for_test("no-such-model.obj"));
    let msg = r
        .err()
        .and_then(|e| e.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    assert!(
        msg.contains("no-such-model.obj") && msg.contains("CI"),
        "{msg:?}"
    );
}
