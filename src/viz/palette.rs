//! Colours: one stable colour per goal (the same in the 3D view and in every
//! plot), and the sphere states.

/// Goal colours in goal order (Tableau 10); goals past the tenth cycle round.
const GOALS: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// The colour of goal `g`.
pub fn goal(g: usize) -> [u8; 4] {
    let [r, gr, b] = GOALS[g % GOALS.len()];
    [r, gr, b, 255]
}

/// A sphere that is off: its goal colour, faded.
pub fn sphere_off(g: usize) -> [u8; 4] {
    let [r, gr, b, _] = goal(g);
    [r, gr, b, 60]
}

/// A sphere that is on: its goal colour, solid.
pub fn sphere_on(g: usize) -> [u8; 4] {
    goal(g)
}

/// The shell around the current goal.
pub const GOAL_MARK: [u8; 4] = [255, 255, 255, 255];
/// Links of the arm.
pub const LINKS: [u8; 4] = [200, 200, 210, 255];
/// Joints of the arm.
pub const JOINTS: [u8; 4] = [90, 90, 100, 255];
/// The hand.
pub const HAND: [u8; 4] = [250, 210, 60, 255];
/// The hand's trail.
pub const TRAIL: [u8; 4] = [250, 210, 60, 160];
/// Overall performance.
pub const OVERALL: [u8; 4] = [235, 235, 235, 255];
/// Intrinsic reward.
pub const INTRINSIC: [u8; 4] = [120, 60, 200, 255];
/// Wasted-trial rate.
pub const WASTED: [u8; 4] = [200, 60, 60, 255];

#[cfg(test)]
mod tests {
    #[test]
    fn goal_colours_are_distinct_for_six_goals_and_stable() {
        let c: Vec<_> = (0..6).map(super::goal).collect();
        for i in 0..6 {
            for j in 0..i {
                assert_ne!(c[i], c[j]);
            }
        }
        assert_eq!(super::goal(0), super::goal(10));
    }
}
