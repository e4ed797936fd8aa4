//! The layout the viewer opens on: the arm in 3D beside the competence and
//! performance plots, the selector's view of things below them.

use super::paths;
use rerun::blueprint::components::PlayState;
use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};

/// The blueprint sent with every recording.
pub fn layout() -> Blueprint {
    let arm = Spatial3DView::new("arm and spheres").with_origin(paths::WORLD);
    let competence =
        TimeSeriesView::new("competence (selector's estimate)").with_origin("competence");
    let performance = TimeSeriesView::new("evaluation performance").with_origin("performance");
    let selector = Tabs::new([
        ContainerLike::from(
            rerun::blueprint::BarChartView::new("values in the last trial's state")
                .with_origin(paths::VALUES),
        ),
        TimeSeriesView::new("values over trials")
            .with_origin("selector/value")
            .into(),
        TimeSeriesView::new("intrinsic reward")
            .with_origin(paths::INTRINSIC)
            .into(),
        TimeSeriesView::new("wasted-trial rate")
            .with_origin(paths::WASTED)
            .into(),
    ])
    .with_name("selector");
    let plots = Vertical::new([
        competence.into(),
        performance.into(),
        selector.into(),
        TextLogView::new("milestones")
            .with_origin(paths::LOG)
            .into(),
    ])
    .with_row_shares([3.0, 3.0, 2.5, 1.5]);
    Blueprint::new(Horizontal::new([arm.into(), plots.into()]).with_column_shares([1.0, 1.0]))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(paths::TRIAL)
                .with_play_state(PlayState::Following),
        )
}
