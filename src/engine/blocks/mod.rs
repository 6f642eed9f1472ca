//! The element families: each file holds one family's block (its [`ElementBlock`] impl)
//! and its builder from the `Model`. This file is the registry: the families in slab
//! order, and what their builders share (lumped masses, materials, error messages).
//!
//! Adding a family = one file here with a [`FamilyBuilder`] and an `ElementBlock`, its
//! `ElementType` in `model`, and one line in [`builders`].
//!
//! [`ElementBlock`]: super::block::ElementBlock

pub mod beam;
pub mod connector;
pub mod continuum;
pub mod hex8;
pub mod hex8_full;
pub mod point;
pub mod quad4;
#[cfg(test)]
pub mod truss;

use super::block::{Block, MaterialConstants};
use crate::error::DeckError;
use crate::material::Law;
use crate::model::{ElementType, Model, Origin, Property};

/// Lumped masses as the builders add them, element by element in model order (the order
/// fixes the rounding of every nodal sum).
pub struct Lumping {
    pub mass: Vec<f64>,
    pub inertia: Vec<[f64; 3]>,
    /// Full rotary inertia tensors from ROTARYI (for rigid bodies).
    pub rotary: Vec<[f64; 6]>,
    pub alpha_mass: Vec<f64>,
    pub element_nodal_mass: Vec<f64>,
}

impl Lumping {
    pub fn new(n_nodes: usize, n_elements: usize) -> Self {
        Lumping {
            mass: vec![0.0; n_nodes],
            inertia: vec![[0.0; 3]; n_nodes],
            rotary: vec![[0.0; 6]; n_nodes],
            alpha_mass: vec![0.0; n_nodes],
            element_nodal_mass: vec![0.0; n_elements],
        }
    }

    /// Element `e` gives `per_node` to each of `nodes` (and its damping share).
    pub fn add(&mut self, e: usize, nodes: &[usize], per_node: f64, alpha: f64) {
        self.element_nodal_mass[e] = per_node;
        for &n in nodes {
            self.mass[n] += per_node;
            self.alpha_mass[n] += per_node * alpha;
        }
    }
}

/// What every builder reads and writes while the model's elements go by.
pub struct BuildContext<'a> {
    pub model: &'a Model,
    /// Reference coordinates (after tie adjustment).
    pub x0: &'a [[f64; 3]],
    pub laws: &'a [Law],
    pub materials: &'a [MaterialConstants],
    pub lump: &'a mut Lumping,
    /// Elements named in a `*Rigid Body` elset: mass only, they move with their body.
    pub in_rigid: &'a [bool],
}

impl<'a> BuildContext<'a> {
    pub fn error(&self, origin: &Origin, msg: impl Into<String>) -> DeckError {
        DeckError::new(origin.clone(), None, msg)
    }

    /// "element E7 (C3D8R): msg" at the element's deck line.
    pub fn element_error(&self, e: usize, msg: impl std::fmt::Display) -> DeckError {
        let el = &self.model.elements[e];
        self.error(
            &el.origin,
            format!(
                "element {} ({}): {msg}",
                self.model.element_name(e),
                el.etype.name()
            ),
        )
    }

    pub fn property(&self, e: usize) -> Option<&'a Property> {
        let model: &'a Model = self.model;
        model.elements[e].property.map(|p| &model.properties[p])
    }

    /// Material and thickness of a continuum element's `*Solid Section`.
    pub fn solid(&self, e: usize) -> Result<(usize, f64), DeckError> {
        match self.property(e) {
            Some(Property::Solid {
                material,
                thickness,
            }) => Ok((*material, *thickness)),
            _ => Err(self.needs(e, "a *Solid Section")),
        }
    }

    /// "element E7 (C3D8R) needs ..."
    pub fn needs(&self, e: usize, what: &str) -> DeckError {
        let el = &self.model.elements[e];
        self.error(
            &el.origin,
            format!(
                "element {} ({}) needs {what}",
                self.model.element_name(e),
                el.etype.name()
            ),
        )
    }

    /// The density of material `mi`, which element `e` needs to be positive.
    pub fn density(&self, e: usize, mi: usize) -> Result<f64, DeckError> {
        let d = self.materials[mi].density;
        if d > 0.0 {
            Ok(d)
        } else {
            let m = &self.model.materials[mi];
            Err(self.error(
                &m.origin,
                format!(
                    "material {} has no positive *Density, needed by element {}",
                    m.name,
                    self.model.element_name(e)
                ),
            ))
        }
    }

    pub fn coordinates<const N: usize>(&self, e: usize) -> [[f64; 3]; N] {
        let nodes = &self.model.elements[e].nodes;
        std::array::from_fn(|i| self.x0[nodes[i]])
    }

    pub fn connectivity<const N: usize>(&self, e: usize) -> [u32; N] {
        let nodes = &self.model.elements[e].nodes;
        std::array::from_fn(|i| nodes[i] as u32)
    }
}

/// Builds one family's block from the model's elements of its types.
pub trait FamilyBuilder {
    /// The element types this builder takes.
    fn types(&self) -> &[ElementType];
    /// Lump element `e`'s mass and, unless it moves with a rigid body, add it to the block.
    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError>;
    /// The finished block (None: the family has no elements with forces, or none at all).
    fn finish(self: Box<Self>) -> Option<Box<dyn Block>>;
}

/// Every family, in slab order (the order fixes the rounding of each node's force sum).
pub fn builders() -> Vec<Box<dyn FamilyBuilder>> {
    vec![
        Box::new(hex8::Builder::default()),
        Box::new(hex8_full::Builder::default()),
        Box::new(quad4::Builder::default()),
        Box::new(beam::Builder::<crate::element::beam::B21Geometry>::default()),
        Box::new(beam::Builder::<crate::element::beam::B31Geometry>::default()),
        Box::new(connector::SpringBuilder::default()),
        Box::new(connector::DashpotBuilder::default()),
        Box::new(point::Builder::default()),
        #[cfg(test)]
        Box::new(truss::Builder::default()),
    ]
}

/// The factor on an element's hourglass stiffness: the hourglass scale factor of the
/// `*Section Controls` its `*Solid Section, controls=` names (1 without).
pub fn hourglass_scale(ctx: &BuildContext, e: usize) -> f64 {
    ctx.model.elements[e]
        .property
        .map_or(1.0, |p| ctx.model.hourglass_scale(p))
}
