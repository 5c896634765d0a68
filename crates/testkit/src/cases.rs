//! How many cases a suite runs, and what a panicking case said.

/// `REGRASP_MUTATIONS` if set to a number, else `default`: the suites' case count.
pub fn cases_from_env(default: usize) -> usize {
    std::env::var("REGRASP_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The message of a caught panic (`catch_unwind`'s payload), empty if it carries none.
///
/// ```
/// let payload = std::panic::catch_unwind(|| panic!("case {}", 7)).unwrap_err();
/// assert_eq!(regrasp_testkit::panic_text(payload.as_ref()), "case 7");
/// ```
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}
