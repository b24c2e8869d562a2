//! Gazebo SDF world importer.
//!
//! What it reads: every `<model>` directly under `<world>`, each `<link>` in it and
//! each `<collision>` of the link whose geometry is a `<box>` (a box), or a
//! `<cylinder>` or `<sphere>` (a circle of its `<radius>`; a cylinder's length is
//! ignored). A shape's pose in the world is model ∘ link ∘ collision (2-D: x, y and
//! yaw; roll and pitch are ignored, since the shapes stand on the floor). The `<state>` block's
//! poses override the model poses, because that is where Gazebo last saw the boxes:
//! a link pose in the state block is already in the world frame and is used as is.
//!
//! A model whose visual uses the obstacle material (`Gazebo/Wood` by default; `*`:
//! every model) becomes an interior obstacle; any other shape becomes a wall.
//!
//! Documented skips: `<plane>` geometry (the ground) and `<include>` elements (model
//! URIs cannot be resolved here). Any other geometry, or a shape without a pose
//! anywhere, is an error naming the model.

use super::ImportError;
use crate::burger::FOOTPRINT_RADIUS;
use crate::geometry::{Circle, OrientedBox, Point, Shape};
use crate::world::{Bounds, World};
use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::f64::consts::PI;

/// Which poses to place models at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PoseSource {
    /// The `<state>` block's poses where present (where the boxes really are).
    #[default]
    State,
    /// The models' own `<pose>` elements only (what the paper's code read).
    Model,
}

/// How to turn an SDF world into a pathlab world: what a caller chooses (the
/// CLI's flags, the REST query, the gRPC fields). Each choice left out is the
/// preset's, or the paper's without one: start (-4.5, -4.5), goal (4.5, 4.5),
/// `Gazebo/Wood` models as obstacles, bounds around every shape.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SdfOptions {
    /// World name; defaults to the SDF `<world name>`.
    pub name: Option<String>,
    /// Start of every run.
    pub start: Option<Point>,
    /// Goal of every run.
    pub goal: Option<Point>,
    /// Which poses place the models.
    pub poses: PoseSource,
    /// A benchmark's start, goal, bounds and obstacle rule.
    pub preset: Option<Preset>,
}

/// What an import runs with once the choices are resolved.
struct Settings {
    start: Point,
    goal: Point,
    /// Visual material whose shapes are interior obstacles (`*`: every model's).
    obstacle_material: &'static str,
    /// World bounds; `None`: the bounding box of every shape, start and goal.
    bounds: Option<Bounds>,
}

impl SdfOptions {
    fn settings(&self) -> Settings {
        let defaults = match self.preset {
            None => Settings {
                start: [-4.5, -4.5],
                goal: [4.5, 4.5],
                obstacle_material: "Gazebo/Wood",
                bounds: None,
            },
            Some(Preset::Barn) => Settings {
                start: BARN_START,
                goal: BARN_GOAL,
                obstacle_material: "*",
                bounds: Some(BARN_BOUNDS),
            },
        };
        Settings {
            start: self.start.unwrap_or(defaults.start),
            goal: self.goal.unwrap_or(defaults.goal),
            ..defaults
        }
    }
}

/// A benchmark's own import settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// BARN (docs/barn.md): start (-2.25, 3), goal (-2.25, 13), bounds x from -4.5 to
    /// 0 and y from 0 to 14, and every model an obstacle (its cylinders carry no
    /// obstacle material).
    Barn,
}

/// BARN's start (docs/barn.md).
pub const BARN_START: Point = [-2.25, 3.0];
/// BARN's goal: the start plus (0, 10).
pub const BARN_GOAL: Point = [-2.25, 13.0];
/// BARN's bounds.
pub const BARN_BOUNDS: Bounds = Bounds {
    min: [-4.5, 0.0],
    max: [0.0, 14.0],
};

impl Preset {
    /// The preset named `name` (`barn`).
    pub fn parse(name: &str) -> Option<Preset> {
        match name {
            "barn" => Some(Preset::Barn),
            _ => None,
        }
    }
}

/// A planar pose: translation and yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose2 {
    x: f64,
    y: f64,
    yaw: f64,
}

impl Pose2 {
    const IDENTITY: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
    };

    /// `self ∘ child`: the child's pose, given relative to `self`, in self's parent frame.
    fn compose(self, child: Pose2) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2 {
            x: self.x + c * child.x - s * child.y,
            y: self.y + s * child.x + c * child.y,
            yaw: wrap_angle(self.yaw + child.yaw),
        }
    }
}

fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI {
        PI
    } else {
        w
    }
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(tag))
}

fn children<'a, 'i: 'a>(
    node: Node<'a, 'i>,
    tag: &'a str,
) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    node.children().filter(move |n| n.has_tag_name(tag))
}

fn numbers(node: Node, what: &str, want: usize) -> Result<Vec<f64>, ImportError> {
    let text = node.text().unwrap_or("").trim();
    let vals: Result<Vec<f64>, _> = text.split_whitespace().map(str::parse::<f64>).collect();
    match vals {
        Ok(v) if v.len() == want && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(ImportError::Sdf(format!(
            "{what}: expected {want} finite numbers, found {text:?}"
        ))),
    }
}

/// Parses a `<pose>` element (x y z roll pitch yaw; `degrees="true"` honoured).
fn parse_pose(node: Node, what: &str) -> Result<Pose2, ImportError> {
    let v = numbers(node, &format!("{what} <pose>"), 6)?;
    let yaw = if node.attribute("degrees") == Some("true") {
        v[5].to_radians()
    } else {
        v[5]
    };
    Ok(Pose2 {
        x: v[0],
        y: v[1],
        yaw,
    })
}

fn optional_pose(node: Node, what: &str) -> Result<Option<Pose2>, ImportError> {
    child(node, "pose").map(|p| parse_pose(p, what)).transpose()
}

/// Poses recorded in the `<state>` block: the model's, and its links' (world frame).
#[derive(Default)]
struct StatePoses {
    model: Option<Pose2>,
    links: HashMap<String, Pose2>,
}

fn read_state(world: Node) -> Result<HashMap<String, StatePoses>, ImportError> {
    let mut out = HashMap::new();
    for state in children(world, "state") {
        for model in children(state, "model") {
            let name = model.attribute("name").unwrap_or("").to_string();
            let what = format!("state of model '{name}'");
            let mut poses = StatePoses {
                model: optional_pose(model, &what)?,
                ..Default::default()
            };
            for link in children(model, "link") {
                let lname = link.attribute("name").unwrap_or("").to_string();
                if let Some(p) = optional_pose(link, &format!("{what}, link '{lname}'"))? {
                    poses.links.insert(lname, p);
                }
            }
            out.insert(name, poses);
        }
    }
    Ok(out)
}

fn material_names<'a>(model: Node<'a, '_>) -> impl Iterator<Item = &'a str> {
    model
        .descendants()
        .filter(|n| n.has_tag_name("material"))
        .filter_map(|m| child(m, "script"))
        .filter_map(|s| child(s, "name"))
        .filter_map(|n| n.text())
        .map(str::trim)
}

/// Imports an SDF world.
pub fn import_sdf(text: &str, options: &SdfOptions) -> Result<World, ImportError> {
    let settings = options.settings();
    let doc = Document::parse(text).map_err(|e| ImportError::Xml(e.to_string()))?;
    let root = doc.root_element();
    let world = if root.has_tag_name("world") {
        root
    } else if root.has_tag_name("sdf") {
        child(root, "world").ok_or_else(|| ImportError::Sdf("no <world> inside <sdf>".into()))?
    } else {
        return Err(ImportError::Sdf(format!(
            "root element is <{}>, expected <sdf> or <world>",
            root.tag_name().name()
        )));
    };
    let state = match options.poses {
        PoseSource::State => read_state(world)?,
        PoseSource::Model => HashMap::new(),
    };

    let mut obstacles = Vec::new();
    let mut walls = Vec::new();
    for model in children(world, "model") {
        let name = model.attribute("name").unwrap_or("");
        if name.is_empty() {
            return Err(ImportError::Sdf("a <model> has no name attribute".into()));
        }
        let what = format!("model '{name}'");
        let own_pose = optional_pose(model, &what)?;
        let st = state.get(name);
        let model_pose = st.and_then(|s| s.model).or(own_pose);
        let is_obstacle = settings.obstacle_material == "*"
            || material_names(model).any(|m| m == settings.obstacle_material);

        let mut boxes = Vec::new();
        for link in children(model, "link") {
            let lname = link.attribute("name").unwrap_or("");
            let lwhat = format!("{what}, link '{lname}'");
            let link_rel = optional_pose(link, &lwhat)?.unwrap_or(Pose2::IDENTITY);
            for collision in children(link, "collision") {
                let cname = collision.attribute("name").unwrap_or("");
                let cwhat = format!("{lwhat}, collision '{cname}'");
                let geometry = child(collision, "geometry")
                    .ok_or_else(|| ImportError::Sdf(format!("{cwhat} has no <geometry>")))?;
                let Some(shape) = geometry.children().find(|n| n.is_element()) else {
                    return Err(ImportError::Sdf(format!("{cwhat} has an empty <geometry>")));
                };
                let kind = shape.tag_name().name();
                let dims = match kind {
                    "plane" => continue,
                    "box" => {
                        let size_node = child(shape, "size").ok_or_else(|| {
                            ImportError::Sdf(format!("{cwhat}: <box> has no <size>"))
                        })?;
                        numbers(size_node, &format!("{cwhat} <box><size>"), 3)?
                    }
                    "cylinder" | "sphere" => {
                        let radius = child(shape, "radius").ok_or_else(|| {
                            ImportError::Sdf(format!("{cwhat}: <{kind}> has no <radius>"))
                        })?;
                        numbers(radius, &format!("{cwhat} <{kind}><radius>"), 1)?
                    }
                    other => {
                        return Err(ImportError::Sdf(format!(
                            "{cwhat}: unsupported geometry <{other}> (<box>, <cylinder>, \
                             <sphere> and <plane> are read)"
                        )))
                    }
                };
                let link_world = match st.and_then(|s| s.links.get(lname)) {
                    Some(p) => *p,
                    None => model_pose
                        .ok_or_else(|| {
                            ImportError::Sdf(format!(
                                "{what} has a <{kind}> but no <pose> anywhere"
                            ))
                        })?
                        .compose(link_rel),
                };
                let coll_rel = optional_pose(collision, &cwhat)?.unwrap_or(Pose2::IDENTITY);
                let p = link_world.compose(coll_rel);
                boxes.push(if kind == "box" {
                    Shape::Box(OrientedBox {
                        center: [p.x, p.y],
                        size: [dims[0], dims[1]],
                        yaw: p.yaw,
                    })
                } else {
                    Shape::Circle(Circle {
                        center: [p.x, p.y],
                        radius: dims[0],
                    })
                });
            }
        }
        if is_obstacle {
            obstacles.extend(boxes);
        } else {
            walls.extend(boxes);
        }
    }

    let name = match &options.name {
        Some(n) => n.clone(),
        None => world.attribute("name").unwrap_or("world").to_string(),
    };
    let bounds = match settings.bounds {
        Some(b) => b,
        None => enclosing_bounds(
            obstacles.iter().chain(&walls),
            &[settings.start, settings.goal],
        ),
    };
    let world = World {
        name,
        bounds,
        start: settings.start,
        goal: settings.goal,
        obstacles,
        walls,
        reference_path: vec![],
    };
    world.validate(FOOTPRINT_RADIUS)?;
    Ok(world)
}

/// The smallest axis-aligned rectangle holding every shape and point.
pub(crate) fn enclosing_bounds<'a>(
    boxes: impl Iterator<Item = &'a Shape>,
    points: &[Point],
) -> Bounds {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut take = |p: Point| {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    };
    for b in boxes {
        let (l, h) = b.aabb();
        take(l);
        take(h);
    }
    points.iter().copied().for_each(&mut take);
    Bounds { min: lo, max: hi }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE_BOX: &str = r#"<sdf version='1.6'><world name='w'>
      <model name='ground_plane'><static>1</static><link name='link'>
        <collision name='c'><geometry><plane><normal>0 0 1</normal></plane></geometry></collision>
      </link></model>
      <model name='crate'><pose>1 2 0.5 0 0 1.5707963267948966</pose>
        <link name='link'><pose>0.5 0 0 0 0 0</pose>
          <collision name='c'><geometry><box><size>2 1 1</size></box></geometry></collision>
          <visual name='v'><material><script><name>Gazebo/Wood</name></script></material></visual>
        </link></model>
      <model name='wall'><pose>0 -3 0 0 0 0</pose><link name='link'>
          <collision name='c'><geometry><box><size>8 0.2 1</size></box></geometry></collision>
      </link></model>
      <state world_name='w'><model name='wall'><pose>0 -4 0 0 0 0</pose></model></state>
    </world></sdf>"#;

    fn opts() -> SdfOptions {
        SdfOptions {
            start: Some([-2.0, 0.0]),
            goal: Some([3.0, 0.0]),
            ..Default::default()
        }
    }

    #[test]
    fn composes_link_within_model_and_applies_state() {
        let w = import_sdf(ONE_BOX, &opts()).unwrap();
        assert_eq!(w.name, "w");
        assert_eq!(w.obstacles.len(), 1);
        let b = *w.obstacles[0].as_box().unwrap();
        // The link's +0.5 m along x becomes +0.5 m along y after the model's 90° yaw.
        assert!((b.center[0] - 1.0).abs() < 1e-12 && (b.center[1] - 2.5).abs() < 1e-12);
        assert!((b.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(w.walls.len(), 1);
        assert_eq!(w.walls[0].center(), [0.0, -4.0]);
        let m = import_sdf(
            ONE_BOX,
            &SdfOptions {
                poses: PoseSource::Model,
                ..opts()
            },
        )
        .unwrap();
        assert_eq!(m.walls[0].center(), [0.0, -3.0]);
    }

    /// Cylinders and spheres are circles of their radius at the same pose as a
    /// box would be (a cylinder's length is ignored).
    #[test]
    fn cylinders_and_spheres_are_circles() {
        for (geometry, r) in [
            (
                "<cylinder><radius>0.4</radius><length>1</length></cylinder>",
                0.4,
            ),
            ("<sphere><radius>0.25</radius></sphere>", 0.25),
        ] {
            let text = ONE_BOX.replace("<box><size>2 1 1</size></box>", geometry);
            let w = import_sdf(&text, &opts()).unwrap();
            let c = w.obstacles[0].as_circle().expect("a circle");
            assert!((c.center[0] - 1.0).abs() < 1e-12 && (c.center[1] - 2.5).abs() < 1e-12);
            assert_eq!(c.radius, r);
        }
    }

    #[test]
    fn errors_name_the_model() {
        let e = import_sdf("<sdf><world name='w'><model", &opts()).unwrap_err();
        assert!(matches!(e, ImportError::Xml(_)), "{e}");
        let mesh = ONE_BOX.replace(
            "<box><size>2 1 1</size></box>",
            "<mesh><uri>crate.dae</uri></mesh>",
        );
        let e = import_sdf(&mesh, &opts()).unwrap_err().to_string();
        assert!(e.contains("model 'crate'") && e.contains("<mesh>"), "{e}");
        let no_radius = ONE_BOX.replace(
            "<box><size>2 1 1</size></box>",
            "<cylinder><length>1</length></cylinder>",
        );
        let e = import_sdf(&no_radius, &opts()).unwrap_err().to_string();
        assert!(e.contains("<cylinder> has no <radius>"), "{e}");
        let nopose = ONE_BOX.replace("<pose>1 2 0.5 0 0 1.5707963267948966</pose>", "");
        let e = import_sdf(&nopose, &opts()).unwrap_err().to_string();
        assert!(e.contains("model 'crate' has a <box> but no <pose>"), "{e}");
        let badpose = ONE_BOX.replace("<pose>0 -3 0 0 0 0</pose>", "<pose>0 x</pose>");
        let e = import_sdf(&badpose, &opts()).unwrap_err().to_string();
        assert!(e.contains("model 'wall' <pose>"), "{e}");
        let e = import_sdf("<html/>", &opts()).unwrap_err().to_string();
        assert!(e.contains("<html>"), "{e}");
    }
}
