//! Which part and which named sets each element belongs to, for the VTK frames: what lets
//! a ParaView user isolate the joint bar with one Threshold instead of looking up element
//! ids in the deck.
//!
//! # Parts
//! A part is what ABAQUS/Viewer colours by default:
//! - in a deck with `*Instance`s, every instance is a part (named as the instance);
//! - elements outside any instance (a plain deck, or the assembly's own elements) form one
//!   part per section assignment (`*Beam Section`, `*Solid Section`, `*Spring`, `*Mass`, ...)
//!   and one per `*Rigid Body` for rigid elements. Such a part is named by the element set
//!   that holds exactly its elements (the set the section names: `RAILS`, `JOINTBAR`,
//!   `BALLAST`, `RIM-1` in the generated 2D track); when no set matches, `SECTION-k` or
//!   `RIGID-BODY-k` (1-based, in the deck's order).
//!
//! Part ids are 0-based, in the order of each part's first element, so a frame's `PART`
//! cell array (Int32) indexes the `PART_NAMES` string array of the frame's field data.
//!
//! # Sets
//! Every `*Elset` of the model (generated ones included, instance-qualified inside
//! instances) becomes a UInt8 cell array `SET_<name>`: 1 for its members, 0 elsewhere.

use crate::model::Model;
use std::collections::BTreeMap;

/// The part id of every element and the flags of every named element set.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellGroups {
    /// Part names, indexed by part id.
    pub part_names: Vec<String>,
    /// Part id of every element (model order).
    pub part: Vec<u32>,
    /// (set name as written, 1 per member element, 0 elsewhere), in the model's set order.
    pub sets: Vec<(String, Vec<u8>)>,
    /// In a deck with `*Instance`s, the part id of every node (model order): its
    /// instance's part, -1 for the assembly's own nodes. The deck's node labels
    /// (`NODE_ID`) are instance-local and repeat across instances; `PART` tells them
    /// apart. Empty without instances.
    pub point_part: Vec<i32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Key {
    Instance(usize),
    Property(usize),
    Rigid(usize),
    Other,
}

impl CellGroups {
    /// The parts and sets of `model`'s elements.
    pub fn of(model: &Model) -> CellGroups {
        let n = model.elements.len();
        let mut rigid_of = vec![None; n];
        for (r, body) in model.rigid_bodies.iter().enumerate() {
            for &e in &body.elements {
                if e < n && rigid_of[e].is_none() {
                    rigid_of[e] = Some(r);
                }
            }
        }
        let key = |e: usize| {
            let el = &model.elements[e];
            match (el.instance, el.property, rigid_of[e]) {
                (Some(i), _, _) => Key::Instance(i),
                (None, Some(p), _) => Key::Property(p),
                (None, None, Some(r)) => Key::Rigid(r),
                (None, None, None) => Key::Other,
            }
        };
        let mut ids: BTreeMap<Key, u32> = BTreeMap::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut keys = Vec::new();
        let mut part = Vec::with_capacity(n);
        for e in 0..n {
            let k = key(e);
            let id = *ids.entry(k).or_insert_with(|| {
                keys.push(k);
                members.push(Vec::new());
                (keys.len() - 1) as u32
            });
            members[id as usize].push(e);
            part.push(id);
        }
        let part_names = keys
            .iter()
            .zip(&members)
            .map(|(&k, m)| part_name(model, k, m))
            .collect();
        let sets = model
            .elsets
            .values()
            .map(|s| {
                let mut flags = vec![0u8; n];
                for &e in &s.members {
                    if let Some(f) = flags.get_mut(e) {
                        *f = 1;
                    }
                }
                (s.name.clone(), flags)
            })
            .collect();
        let point_part = if model.instances.is_empty() {
            Vec::new()
        } else {
            let of_instance: Vec<i32> = (0..model.instances.len())
                .map(|i| ids.get(&Key::Instance(i)).map_or(-1, |&id| id as i32))
                .collect();
            model
                .nodes
                .iter()
                .map(|nd| nd.instance.map_or(-1, |i| of_instance[i]))
                .collect()
        };
        CellGroups {
            part_names,
            part,
            sets,
            point_part,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.part.is_empty() && self.sets.is_empty()
    }

    /// "0 = RAILS, 1 = JOINTBAR, ...": the id table in one line.
    pub fn part_table(&self) -> String {
        self.part_names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{i} = {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The name of a part: its instance, or the element set holding exactly its elements (the
/// first such in the model's set order, preferring a set outside any instance), or a
/// numbered fallback.
fn part_name(model: &Model, key: Key, members: &[usize]) -> String {
    if let Key::Instance(i) = key {
        return model.instances[i].clone();
    }
    let exact: Vec<&str> = model
        .elsets
        .values()
        .filter(|s| s.members == members)
        .map(|s| s.name.as_str())
        .collect();
    if let Some(name) = exact
        .iter()
        .find(|n| !n.contains('.'))
        .or_else(|| exact.first())
    {
        return name.to_string();
    }
    match key {
        Key::Property(p) => format!("SECTION-{}", p + 1),
        Key::Rigid(r) => format!("RIGID-BODY-{}", r + 1),
        _ => "OTHER".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DECK: &str = "*Node\n1, 0, 0\n2, 1, 0\n3, 2, 0\n4, 3, 0\n\
        *Element, type=B21, elset=RAIL\n1, 1, 2\n2, 2, 3\n\
        *Element, type=B21, elset=BAR\n3, 3, 4\n\
        *Element, type=B21\n4, 1, 4\n\
        *Elset, elset=MIDDLE\n2, 3\n\
        *Material, name=STEEL\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n\
        *Beam Section, elset=RAIL, material=STEEL, section=RECT\n0.1, 0.1\n\
        *Beam Section, elset=BAR, material=STEEL, section=RECT\n0.1, 0.1\n\
        *Elset, elset=LOOSE\n4\n\
        *Beam Section, elset=LOOSE, material=STEEL, section=RECT\n0.1, 0.1\n";

    #[test]
    fn sections_make_parts_named_by_their_sets_and_every_elset_is_flagged() {
        let model = crate::deck::reader::read_str(DECK, "parts.inp").unwrap();
        let g = CellGroups::of(&model);
        assert_eq!(g.part_names, ["RAIL", "BAR", "LOOSE"]);
        assert_eq!(g.part, [0, 0, 1, 2]);
        assert_eq!(g.part_table(), "0 = RAIL, 1 = BAR, 2 = LOOSE");
        let set = |name: &str| &g.sets.iter().find(|(n, _)| n == name).unwrap().1;
        assert_eq!(set("MIDDLE"), &[0, 1, 1, 0]);
        assert_eq!(set("BAR"), &[0, 0, 1, 0]);
        assert_eq!(g.sets.len(), 4);
    }
}
