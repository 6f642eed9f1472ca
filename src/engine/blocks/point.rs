//! Elements without internal force: MASS and ROTARYI lump their mass and rotary inertia
//! at their node; the rigid R2D2 and R3D4 only shape a rigid body (its contact surface).

use super::{BuildContext, FamilyBuilder};
use crate::engine::block::Block;
use crate::error::DeckError;
use crate::model::{ElementType, Property};

#[derive(Default)]
pub struct Builder {
    /// The model's extent, taken once at the first rigid element.
    extent: Option<f64>,
}

impl FamilyBuilder for Builder {
    fn types(&self) -> &[ElementType] {
        &[
            ElementType::MASS,
            ElementType::ROTARYI,
            ElementType::R2D2,
            ElementType::R3D4,
        ]
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        let el = &ctx.model.elements[e];
        match el.etype {
            ElementType::MASS => match ctx.property(e) {
                Some(Property::Mass { mass }) => ctx.lump.add(e, &el.nodes, *mass, 0.0),
                _ => return Err(ctx.needs(e, "a *Mass on its elset")),
            },
            ElementType::ROTARYI => match ctx.property(e) {
                Some(Property::RotaryInertia { inertia }) => {
                    let n = el.nodes[0];
                    for k in 0..3 {
                        ctx.lump.inertia[n][k] += inertia[k];
                    }
                    for k in 0..6 {
                        ctx.lump.rotary[n][k] += inertia[k];
                    }
                }
                _ => return Err(ctx.needs(e, "a *Rotary Inertia on its elset")),
            },
            ElementType::R2D2 | ElementType::R3D4 if !ctx.in_rigid[e] => {
                return Err(DeckError::new(
                    el.origin.clone(),
                    Some("*Element"),
                    format!(
                        "rigid element {} ({}) is outside any *Rigid Body: it has no mass and nothing moves it; name its elset in a *Rigid Body, elset=",
                        ctx.model.element_name(e),
                        el.etype.name()
                    ),
                ))
            }
            ElementType::R2D2 | ElementType::R3D4 => {
                let extent = *self.extent.get_or_insert_with(|| model_extent(ctx.x0));
                refuse_degenerate_facet(e, ctx, extent)?
            }
            _ => {}
        }
        Ok(())
    }

    fn finish(self: Box<Self>) -> Option<Box<dyn Block>> {
        None
    }
}

/// A rigid segment of no length or a facet of no area gives the contact no normal: the
/// wheel it shapes would fall through the rail. Refused with the element's line. "No
/// length" is relative to the element's own extent in the model (1e-9 of the model's
/// bounding box), so a millimetre model and a kilometre model are judged alike.
fn refuse_degenerate_facet(e: usize, ctx: &BuildContext, extent: f64) -> Result<(), DeckError> {
    let el = &ctx.model.elements[e];
    let x = |i: usize| ctx.x0[el.nodes[i]];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let (size, what) = match el.etype {
        ElementType::R2D2 => (norm(sub(x(1), x(0))), "length"),
        ElementType::R3D4 => {
            // Twice the area of the quadrilateral: the cross product of its diagonals.
            let (d1, d2) = (sub(x(2), x(0)), sub(x(3), x(1)));
            let c = [
                d1[1] * d2[2] - d1[2] * d2[1],
                d1[2] * d2[0] - d1[0] * d2[2],
                d1[0] * d2[1] - d1[1] * d2[0],
            ];
            (norm(c).sqrt(), "area")
        }
        _ => return Ok(()),
    };
    if size <= 1e-9 * extent {
        return Err(DeckError::new(
            el.origin.clone(),
            Some("*Element"),
            format!(
                "rigid element {} ({}) has no {what}: its nodes coincide, so it gives the contact no normal (a wheel would fall through)",
                ctx.model.element_name(e),
                el.etype.name()
            ),
        ));
    }
    Ok(())
}

/// The diagonal of the nodes' bounding box (1 for a model of one point).
fn model_extent(x0: &[[f64; 3]]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in x0 {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let d: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    if d > 0.0 {
        d
    } else {
        1.0
    }
}
