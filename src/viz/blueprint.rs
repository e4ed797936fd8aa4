//! The layout the viewer opens on: the arm in 3D above the milestones, the
//! competence, performance, wasted-trial and value plots beside them.
//!
//! Written as blueprint archetypes rather than with `rerun::blueprint`'s
//! builders, because those (rerun 0.36) cannot set a view's properties: the
//! 3D eye that frames the arm and every sphere, and the fixed 0–1 axes. The
//! entity layout is the one the viewer reads (and the builders write):
//! `container/<id>`, `view/<id>` with `ViewContents` and one entity per
//! property archetype beneath it, `viewport`, and the three panels.

use super::event::RunInfo;
use super::paths;
use super::target::APP_ID;
use rerun::external::re_log_types::{BlueprintActivationCommand, RecordingId};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, LineGrid3D, PanelBlueprint, PlotLegend, ScalarAxis,
    TextLogColumns, TimeAxis, TimePanelBlueprint, ViewBlueprint, ViewContents, ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{
    ActiveTab, ColumnShare, ContainerKind, Corner2D, Eye3DKind, IncludedContent,
    LockRangeDuringZoom, PanelState, PlayState, QueryExpression, RootContainer, RowShare,
    TextLogColumn, TimeRange, TimelineColumn, TimelineName, ViewClass,
};
use rerun::external::re_sdk_types::blueprint::datatypes as bpd;
use rerun::external::re_sdk_types::components::Plane3D;
use rerun::external::re_sdk_types::{AsComponents, SerializedComponentBatch, datatypes};
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};

/// The viewer's default vertical field of view (degrees), which the eye's
/// distance is reckoned for.
const FOV_Y_DEG: f32 = 55.0;

/// Direction from the scene's centre to the eye, in the root frame (x
/// backwards, y to the robot's right, z up): in front of the robot, to its
/// right and a little above. Of the directions from the front and the right
/// side, it is one of the few from which none of the shipped layouts' six
/// spheres hides another, short of looking straight down.
const EYE_DIRECTION: [f32; 3] = [-0.74, 0.62, 0.3];

/// How much farther the eye is than the home posture and spheres need: room
/// for the arm, whose elbow swings towards the eye on some reaches.
const MARGIN: f32 = 1.3;

/// Metres between the floor grid's lines.
const GRID_SPACING: f32 = 0.1;

/// Trials the values plot shows, up to the time cursor.
const VALUES_OVER: i64 = 200;

/// The value axis of rates and estimates: 0 to 1, with room for the lines
/// at either end.
const UNIT: [f64; 2] = [-0.03, 1.05];

/// The parts of a layout, before ids are given out.
enum Part {
    View {
        class: &'static str,
        name: &'static str,
        origin: String,
        /// Property archetypes, each logged under the view by its name.
        properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
    },
    Container {
        kind: ContainerKind,
        name: Option<&'static str>,
        /// Column shares for a horizontal container, row shares for a vertical one.
        shares: Vec<f32>,
        parts: Vec<Part>,
        /// The tab shown first, for tabs.
        active: Option<usize>,
    },
}

fn view(class: &'static str, name: &'static str, origin: &str) -> Part {
    Part::View {
        class,
        name,
        origin: origin.to_string(),
        properties: Vec::new(),
    }
}

/// A time-series view whose value axis is fixed to `range`, and whose
/// time axis runs from the first trial to the time cursor (the newest
/// trial while the viewer follows the run).
fn series(name: &'static str, origin: &str, range: Option<[f64; 2]>) -> Part {
    series_since(
        name,
        origin,
        range,
        datatypes::TimeRangeBoundary::Absolute(datatypes::TimeInt(0)),
    )
}

/// A time-series view whose time axis runs from `start` to the time cursor.
fn series_since(
    name: &'static str,
    origin: &str,
    range: Option<[f64; 2]>,
    start: datatypes::TimeRangeBoundary,
) -> Part {
    let to_cursor = TimeAxis::new().with_view_range(TimeRange(datatypes::TimeRange {
        start,
        end: datatypes::TimeRangeBoundary::AT_CURSOR,
    }));
    let mut properties = vec![("TimeAxis", to_cursor.as_serialized_batches())];
    if let Some(range) = range {
        let axis = ScalarAxis::new()
            .with_range(datatypes::Range1D(range))
            .with_zoom_lock(LockRangeDuringZoom(true.into()));
        properties.push(("ScalarAxis", axis.as_serialized_batches()));
    }
    Part::View {
        class: "TimeSeries",
        name,
        origin: origin.to_string(),
        properties,
    }
}

/// `part` with the property archetype `arch` (a view's; nothing for a container).
fn with(mut part: Part, property: &'static str, arch: &dyn AsComponents) -> Part {
    if let Part::View { properties, .. } = &mut part {
        properties.push((property, arch.as_serialized_batches()));
    }
    part
}

/// The legend in `corner`, or none.
fn legend(corner: Option<Corner2D>) -> PlotLegend {
    match corner {
        Some(corner) => PlotLegend::new().with_corner(corner),
        None => PlotLegend::new().with_visible(false),
    }
}

fn container(kind: ContainerKind, shares: &[f32], parts: Vec<Part>) -> Part {
    Part::Container {
        kind,
        name: None,
        shares: shares.to_vec(),
        parts,
        active: None,
    }
}

/// Where the 3D view looks from and at, and where its floor grid lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    /// Height of the floor grid: under everything framed.
    pub floor: f32,
}

/// The orbital eye that sees every point of `points` (sphere centres with
/// their radii, the arm's frame origins with none): it looks at the centre
/// of their bounding box from [`EYE_DIRECTION`], [`MARGIN`] times as far as
/// each needs to lie within the vertical field of view, which is the
/// narrower one (the view is wider than tall).
pub fn framing(points: &[([f32; 3], f32)]) -> Option<Framing> {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for (p, r) in points {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i] - r);
            hi[i] = hi[i].max(p[i] + r);
        }
    }
    if points.is_empty() || (0..3).any(|i| !(lo[i].is_finite() && hi[i].is_finite())) {
        return None;
    }
    let target = [0, 1, 2].map(|i| (lo[i] + hi[i]) / 2.0);
    let dot = |a: [f32; 3], b: [f32; 3]| (0..3).map(|i| a[i] * b[i]).sum::<f32>();
    let norm = dot(EYE_DIRECTION, EYE_DIRECTION).sqrt();
    let towards_eye = EYE_DIRECTION.map(|v| v / norm);
    let tan_half = (FOV_Y_DEG.to_radians() / 2.0).tan();
    // A point `along` the axis towards the eye and `across` it from the
    // target is in view from distance D when across + r <= (D - along - r)
    // · tan(half field): D >= along + r + (across + r) / tan(half field).
    let distance = points
        .iter()
        .map(|(p, r)| {
            let offset = [0, 1, 2].map(|i| p[i] - target[i]);
            let along = dot(offset, towards_eye);
            let across = (dot(offset, offset) - along * along).max(0.0).sqrt();
            along + r + (across + r) / tan_half
        })
        .fold(0.05f32, f32::max);
    let distance = MARGIN * distance;
    Some(Framing {
        eye: [0, 1, 2].map(|i| target[i] + towards_eye[i] * distance),
        target,
        floor: lo[2],
    })
}

/// What the 3D view must show of a run: every sphere and the arm at home.
fn scene_points(info: &RunInfo) -> Vec<([f32; 3], f32)> {
    let spheres = info.centres.iter().copied().zip(info.radii.iter().copied());
    let arm = info.home.iter().map(|&p| (p, 0.0));
    spheres.chain(arm).collect()
}

/// The layout for the run described by `info`.
fn layout(info: &RunInfo) -> Part {
    let unit = Some(UNIT);
    let mut properties = Vec::new();
    if let Some(f) = framing(&scene_points(info)) {
        let eye = EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position(f.eye)
            .with_look_target(f.target)
            .with_eye_up([0.0, 0.0, 1.0]);
        properties.push(("EyeControls3D", eye.as_serialized_batches()));
        // The floor under the arm and spheres, not through them.
        let grid = LineGrid3D::new()
            .with_plane(Plane3D::new([0.0, 0.0, 1.0], f.floor))
            .with_spacing(GRID_SPACING);
        properties.push(("LineGrid3D", grid.as_serialized_batches()));
    }
    let arm = Part::View {
        class: "3D",
        name: "arm and spheres",
        origin: paths::WORLD.to_string(),
        properties,
    };
    let values = Part::Container {
        kind: ContainerKind::Tabs,
        name: Some("selector"),
        shares: Vec::new(),
        parts: vec![
            // Each trial's values jump with its state: the latest trials
            // only, in the goals' colours (the legend is the other plots').
            with(
                series_since(
                    "selector's values (last 200 trials)",
                    paths::VALUE,
                    None,
                    datatypes::TimeRangeBoundary::CursorRelative(datatypes::TimeInt(-VALUES_OVER)),
                ),
                "PlotLegend",
                &legend(None),
            ),
            view(
                "BarChart",
                "values in the last trial's state",
                paths::VALUES,
            ),
            series("intrinsic reward", paths::INTRINSIC, None),
        ],
        active: Some(0),
    };
    let plots = container(
        ContainerKind::Vertical,
        &[3.0, 2.4, 2.0],
        vec![
            series("competence (selector's estimate)", paths::COMPETENCE, unit),
            // Once learned, every line runs along 1: the legend below them.
            with(
                series("evaluation performance", paths::PERFORMANCE, unit),
                "PlotLegend",
                &legend(Some(Corner2D::RightBottom)),
            ),
            container(
                ContainerKind::Horizontal,
                &[1.0, 1.0],
                vec![
                    with(
                        series("wasted-trial rate", paths::WASTED, unit),
                        "PlotLegend",
                        &legend(Some(Corner2D::RightTop)),
                    ),
                    values,
                ],
            ),
        ],
    );
    // The milestones' text only, which names its trial and epoch: no
    // timeline, entity path or level columns.
    let columns = TextLogColumns::new()
        .with_timeline_columns([paths::TRIAL, paths::EPOCH, paths::STEP].map(|t| {
            TimelineColumn(bpd::TimelineColumn {
                visible: false.into(),
                timeline: t.into(),
            })
        }))
        .with_text_log_columns(
            [
                (bpd::TextLogColumnKind::EntityPath, false),
                (bpd::TextLogColumnKind::LogLevel, false),
                (bpd::TextLogColumnKind::Body, true),
            ]
            .map(|(kind, visible)| {
                TextLogColumn(bpd::TextLogColumn {
                    visible: visible.into(),
                    kind,
                })
            }),
        );
    let milestones = Part::View {
        class: "TextLog",
        name: "milestones",
        origin: paths::LOG.to_string(),
        properties: vec![("TextLogColumns", columns.as_serialized_batches())],
    };
    let left = container(ContainerKind::Vertical, &[2.6, 1.0], vec![arm, milestones]);
    container(ContainerKind::Horizontal, &[1.15, 1.0], vec![left, plots])
}

/// A fixed, well-formed (version 4) UUID for the `n`th part of the layout:
/// the same layout gets the same ids.
fn uuid(n: usize) -> [u8; 16] {
    let mut b = *b"grail-blueprint\0";
    b[14] = (n >> 8) as u8;
    b[15] = n as u8;
    b[6] = (b[6] & 0x0f) | 0x40;
    b[8] = (b[8] & 0x3f) | 0x80;
    b
}

fn hyphenated(b: [u8; 16]) -> String {
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// Log `part` (and what it holds) to the blueprint stream `bp`; returns its
/// blueprint path.
fn log_part(bp: &RecordingStream, part: &Part, next: &mut usize) -> RecordingStreamResult<String> {
    let id = hyphenated(uuid(*next));
    *next += 1;
    match part {
        Part::View {
            class,
            name,
            origin,
            properties,
        } => {
            let path = format!("view/{id}");
            bp.log(
                format!("{path}/ViewContents"),
                &ViewContents::new([QueryExpression("$origin/**".into())]),
            )?;
            bp.log(
                path.as_str(),
                &ViewBlueprint::new(ViewClass((*class).into()))
                    .with_display_name(*name)
                    .with_space_origin(origin.as_str()),
            )?;
            for (property, batches) in properties {
                bp.log_serialized_batches(format!("{path}/{property}"), false, batches.clone())?;
            }
            Ok(path)
        }
        Part::Container {
            kind,
            name,
            shares,
            parts,
            active,
        } => {
            let mut children = Vec::with_capacity(parts.len());
            for p in parts {
                children.push(log_part(bp, p, next)?);
            }
            let mut arch = ContainerBlueprint::new(*kind)
                .with_contents(children.iter().map(|c| IncludedContent(c.as_str().into())));
            if let Some(name) = name {
                arch = arch.with_display_name(*name);
            }
            let shares = shares.iter().map(|&s| datatypes::Float32(s));
            arch = match kind {
                ContainerKind::Horizontal => arch.with_col_shares(shares.map(ColumnShare)),
                ContainerKind::Vertical => arch.with_row_shares(shares.map(RowShare)),
                _ => arch,
            };
            if let Some(tab) = active.and_then(|i| children.get(i)) {
                arch = arch.with_active_tab(ActiveTab(tab.as_str().into()));
            }
            let path = format!("container/{id}");
            bp.log(path.as_str(), &arch)?;
            Ok(path)
        }
    }
}

/// Send the layout for the run described by `info` to `rec`, and make it
/// the active and default blueprint of grail's recordings.
pub fn send(rec: &RecordingStream, info: &RunInfo) -> RecordingStreamResult<()> {
    let (bp, storage) = RecordingStreamBuilder::new(APP_ID)
        .recording_id(RecordingId::random())
        .blueprint()
        .memory()?;
    // The viewer reads blueprint data on this timeline.
    bp.set_time_sequence("blueprint", 0);
    let root = layout(info);
    let mut next = 0;
    log_part(&bp, &root, &mut next)?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(datatypes::Uuid { bytes: uuid(0) })),
    )?;
    // The side panels start closed, so the views get the whole window;
    // the time panel is its one-line bar, playing at the newest trial.
    for panel in ["blueprint_panel", "selection_panel"] {
        bp.log(
            panel,
            &PanelBlueprint::new().with_state(PanelState::Collapsed),
        )?;
    }
    bp.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TimelineName(paths::TRIAL.into()))
            .with_play_state(PlayState::Following),
    )?;
    let msgs = storage.take();
    let Some(id) = msgs.first().map(|m| m.store_id().clone()) else {
        return Ok(());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id: id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> RunInfo {
        RunInfo {
            title: "t".into(),
            goals: vec!["a".into(), "b".into()],
            centres: vec![[-0.2, 0.0, -0.1], [-0.3, 0.35, 0.05]],
            radii: vec![0.03, 0.04],
            hand_radius: 0.02,
            learned: 0.9,
            trials_per_epoch: 4,
            wasted_window: 100,
            competence_by_state: true,
            home: vec![[0.0, 0.0, 0.0], [0.0, 0.1, 0.18], [-0.2, 0.18, -0.1]],
        }
    }

    #[test]
    fn the_eye_sees_every_sphere_and_the_arm_within_the_field_of_view() {
        let points = scene_points(&info());
        let f = framing(&points).expect("a framing");
        let sub = |a: [f32; 3], b: [f32; 3]| [0, 1, 2].map(|i| a[i] - b[i]);
        let dot = |a: [f32; 3], b: [f32; 3]| (0..3).map(|i| a[i] * b[i]).sum::<f32>();
        let axis = sub(f.target, f.eye);
        let len = dot(axis, axis).sqrt();
        let half = (FOV_Y_DEG / 2.0).to_radians();
        let mut widest = 0.0f32;
        for (p, r) in points {
            let to = sub(p, f.eye);
            let d = dot(to, to).sqrt();
            // The angle off the view axis, plus what the radius subtends.
            let off = (dot(to, axis) / (d * len)).clamp(-1.0, 1.0).acos() + (r / d).asin();
            assert!(
                off < half,
                "{p:?} is {off} rad off axis, the half field is {half}"
            );
            widest = widest.max(off);
        }
        // And not much farther than the margin asks: something is near the edge.
        assert!(
            widest > 0.5 * half,
            "the widest point is {widest} rad off axis"
        );
        // In front of the robot (x < 0), to its right (y > 0), above (z > 0).
        assert!(f.eye[0] < f.target[0] && f.eye[1] > f.target[1] && f.eye[2] > f.target[2]);
        assert!((f.floor - (-0.13)).abs() < 1e-6, "floor {}", f.floor);
        assert_eq!(framing(&[]), None);
    }

    #[test]
    fn ids_are_distinct_well_formed_uuids() {
        let ids: Vec<String> = (0..20).map(|n| hyphenated(uuid(n))).collect();
        for (i, id) in ids.iter().enumerate() {
            assert_eq!(id.len(), 36, "{id}");
            assert_eq!(&id[14..15], "4", "{id}");
            assert!(ids[..i].iter().all(|other| other != id), "{id}");
        }
    }

    #[test]
    fn the_blueprint_is_one_store_ending_in_its_activation() {
        let (rec, storage) = RecordingStreamBuilder::new("grail-test")
            .memory()
            .expect("memory recording");
        send(&rec, &info()).expect("blueprint");
        let msgs = storage.take();
        use rerun::log::LogMsg;
        let blueprint: Vec<_> = msgs
            .iter()
            .filter(|m| m.store_id().kind() == rerun::StoreKind::Blueprint)
            .collect();
        assert!(
            blueprint.len() > 10,
            "{} blueprint messages",
            blueprint.len()
        );
        let Some(LogMsg::BlueprintActivationCommand(cmd)) = blueprint.last() else {
            panic!("the blueprint does not end with its activation");
        };
        assert!(cmd.make_active && cmd.make_default);
        assert!(blueprint.iter().all(|m| m.store_id() == &cmd.blueprint_id));
    }
}
