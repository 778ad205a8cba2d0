//! The end-effector file (`primos-end-effector`, version 1): the world position of one robot link
//! along named movements on one time grid — what the editor exports next to the trajectories.
//! `{"format":"primos-end-effector","version":1,"robot":…,"link":…,"t":[…],
//! "paths":[{"name":…,"xyz":[[x,y,z],…]}]}`

use serde::Serialize;

use super::error::Result;
use super::schema::{Node, document, text};

pub const END_EFFECTOR_FORMAT: &str = "primos-end-effector";
pub const END_EFFECTOR_VERSION: u32 = 1;

/// Paths of one link: `paths[i].1[k]` is the link's world position at `t[k]` along movement i.
#[derive(Debug, Clone, PartialEq)]
pub struct EndEffectorPaths {
    pub robot: String,
    pub link: String,
    pub t: Vec<f64>,
    pub paths: Vec<(String, Vec<[f64; 3]>)>,
}

#[derive(Serialize)]
struct Doc<'a> {
    format: &'static str,
    version: u32,
    robot: &'a str,
    link: &'a str,
    t: &'a [f64],
    paths: Vec<PathDoc<'a>>,
}

#[derive(Serialize)]
struct PathDoc<'a> {
    name: &'a str,
    xyz: &'a [[f64; 3]],
}

/// Serializes end-effector paths (pretty-printed).
pub fn end_effector_to_json(p: &EndEffectorPaths) -> Result<String> {
    let doc = Doc {
        format: END_EFFECTOR_FORMAT,
        version: END_EFFECTOR_VERSION,
        robot: &p.robot,
        link: &p.link,
        t: &p.t,
        paths: p
            .paths
            .iter()
            .map(|(name, xyz)| PathDoc { name, xyz })
            .collect(),
    };
    super::to_json("end-effector paths", &doc, true)
}

/// Reads an end-effector file back, checking that every path has a point per time step.
pub fn parse_end_effector(file: &str, bytes: &[u8]) -> Result<EndEffectorPaths> {
    let text = text(file, bytes)?;
    let json = document(file, text, END_EFFECTOR_FORMAT, END_EFFECTOR_VERSION)?;
    let root = Node::new(file, &json);
    let robot = root.field("robot")?.string("robot")?.to_string();
    let link = root.field("link")?.string("link")?.to_string();
    let t = root.field("t")?.numbers("t")?;
    let mut paths = Vec::new();
    for node in root.field("paths")?.array("paths")? {
        let name = node.field("name")?.string("name")?.to_string();
        let xyz_node = node.field("xyz")?;
        let points = xyz_node.array_of_len("xyz", t.len())?;
        let xyz = points
            .iter()
            .map(|p| {
                let v = p.numbers_of_len("xyz point", 3)?;
                Ok([v[0], v[1], v[2]])
            })
            .collect::<Result<Vec<_>>>()?;
        paths.push((name, xyz));
    }
    Ok(EndEffectorPaths {
        robot,
        link,
        t,
        paths,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_exactly_and_checks_lengths() {
        let p = EndEffectorPaths {
            robot: "arm".into(),
            link: "hand".into(),
            t: vec![0.0, 0.5, 1.0],
            paths: vec![(
                "mean".into(),
                vec![[0.1, 0.2, 0.3], [1.0 / 3.0, -2.5, 1e-17], [0.0, 0.0, 7.0]],
            )],
        };
        let text = end_effector_to_json(&p).unwrap();
        assert!(text.contains("\"format\": \"primos-end-effector\""));
        assert_eq!(parse_end_effector("e.json", text.as_bytes()).unwrap(), p);
        // a path one point short of the time grid
        let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
        doc["paths"][0]["xyz"].as_array_mut().unwrap().pop();
        let short = doc.to_string();
        let err = parse_end_effector("e.json", short.as_bytes()).unwrap_err();
        assert!(err.to_string().contains("e.json"), "{err}");
        assert!(err.to_string().contains("3 are expected"), "{err}");
    }
}
