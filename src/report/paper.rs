//! What Santucci et al. (2019) report, to set beside our numbers.

/// The paper's claim for a (scenario, selector), if it makes one.
pub fn claim(scenario: &str, selector: &str) -> Option<&'static str> {
    match (scenario, selector) {
        ("contextual", "c-grail") => Some("all 6 goals learned in about 2000 trials"),
        ("contextual", "grail") => Some("high competence in only 2 of 6 goals at trial 4000"),
        ("interdependent", "m-grail") => Some("perfect overall performance after about 975 epochs"),
        ("interdependent", "c-grail") => {
            Some("high on all goals only at the very end (1500 epochs)")
        }
        _ => None,
    }
}
