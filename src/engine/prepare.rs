//! Model -> Engine: element blocks (each family builds its own, `blocks`), lumped
//! masses, rigid bodies, ties, contact, the force slab and its gather map.

use super::block::MaterialConstants;
use super::blocks::{builders, BuildContext, Lumping};
use super::rigid::RigidBody;
use super::{Engine, GatherMap, Mesh, Slot};
use crate::element::rigid::MassProperties;
use crate::element::{hex8, quad4};
use crate::error::DeckError;
use crate::material::Law;
use crate::model::{ElementType, Model, Origin};
use crate::state::State;

fn err(origin: &Origin, msg: impl Into<String>) -> DeckError {
    DeckError::new(origin.clone(), None, msg)
}

/// The laws and the constants the element loop needs of each material.
fn materials(model: &Model) -> Result<(Vec<Law>, Vec<MaterialConstants>), DeckError> {
    let mut laws = Vec::with_capacity(model.materials.len());
    let mut materials = Vec::with_capacity(model.materials.len());
    for m in &model.materials {
        let law = Law::from_model(m)
            .map_err(|msg| err(&m.origin, format!("material {}: {msg}", m.name)))?;
        let el = *law.elastic();
        let density = m.density.unwrap_or(0.0);
        let wave = |modulus: f64| {
            if density > 0.0 {
                (modulus / density).sqrt()
            } else {
                0.0
            }
        };
        materials.push(MaterialConstants {
            density,
            wave_speed_3d: wave(el.dilatational_modulus()),
            wave_speed_plane: wave(el.plane_stress_modulus()),
            damping_alpha: m.damping_alpha,
        });
        laws.push(law);
    }
    Ok((laws, materials))
}

/// Build the engine of a model and the state a run starts from. Errors point at the deck
/// line of the offending element, section or material.
pub fn prepare(model: &Model) -> Result<(Engine, State), DeckError> {
    let n_nodes = model.nodes.len();
    let mut x0: Vec<[f64; 3]> = model.nodes.iter().map(|n| n.x).collect();
    // Ties first: adjusted slave nodes move (strain-free) before any geometry is built.
    let (ties, warnings) = super::tie::TieSet::build(model, &mut x0)?;
    let planar = model.is_planar();
    let (laws, materials) = materials(model)?;

    // Deformable elements named in a *Rigid Body elset become part of the body.
    let mut in_rigid = vec![false; model.elements.len()];
    for rb in &model.rigid_bodies {
        for &e in &rb.elements {
            in_rigid[e] = true;
        }
    }
    let mut lump = Lumping::new(n_nodes, model.elements.len());
    let mut families = builders();
    let family_of = |t: ElementType, families: &[Box<dyn super::blocks::FamilyBuilder>]| {
        families.iter().position(|f| f.types().contains(&t))
    };
    {
        let mut ctx = BuildContext {
            model,
            x0: &x0,
            laws: &laws,
            materials: &materials,
            lump: &mut lump,
            in_rigid: &in_rigid,
        };
        for (e, el) in model.elements.iter().enumerate() {
            let f = family_of(el.etype, &families).ok_or_else(|| {
                err(
                    &el.origin,
                    format!("element type {} has no element family", el.etype.name()),
                )
            })?;
            families[f].add(e, &mut ctx)?;
        }
    }
    let blocks: Vec<Box<dyn super::block::Block>> =
        families.into_iter().filter_map(|f| f.finish()).collect();
    let mut slots = vec![None; model.elements.len()];
    for (b, block) in blocks.iter().enumerate() {
        for (i, &e) in block.elements().iter().enumerate() {
            slots[e] = Some(Slot {
                block: b as u32,
                index: i as u32,
            });
        }
    }
    refuse_unsupported(model, &blocks, &slots)?;

    let damping_alpha: Vec<f64> = (0..n_nodes)
        .map(|n| {
            if lump.mass[n] > 0.0 {
                lump.alpha_mass[n] / lump.mass[n]
            } else {
                0.0
            }
        })
        .collect();

    ties.transfer_mass(&mut lump.mass);
    let (rigid, rigid_of_node) = rigid_bodies(model, &x0, planar, &mut lump)?;
    let equations = super::equation::EquationSet::build(model, |n| {
        if rigid_of_node[n].is_some() {
            Some("moves with a rigid body, kinematic coupling or MPC")
        } else if ties.slaves.contains(&(n as u32)) {
            Some("is a tied slave node")
        } else {
            None
        }
    })?;
    check_masses(
        model,
        &lump,
        &rigid_of_node,
        &ties.slaves,
        &slots,
        &equations,
    )?;

    // The slab: every block's slots in block order (`blocks::builders` fixes it).
    let mut slab_nodes = Vec::new();
    let mut mslab_nodes = Vec::new();
    let mut slab_start = Vec::with_capacity(blocks.len());
    for b in &blocks {
        slab_start.push((slab_nodes.len(), mslab_nodes.len()));
        for i in 0..b.len() {
            slab_nodes.extend_from_slice(b.nodes(i));
            if b.moment_slots() > 0 {
                mslab_nodes.extend_from_slice(b.nodes(i));
            }
        }
    }
    let gather = GatherMap::from_slots(n_nodes, &slab_nodes);
    let mgather = GatherMap::from_slots(n_nodes, &mslab_nodes);

    let has_rotations =
        !rigid.is_empty() || lump.inertia.iter().any(|j| j.iter().any(|&x| x > 0.0));
    let has_damping = damping_alpha.iter().any(|&a| a != 0.0);
    let contact = crate::contact::ContactSet::build(model, planar)?;
    reject_initial_overclosures(model, &contact, &x0)?;
    let engine = Engine {
        mesh: Mesh::of(model),
        planar,
        has_rotations,
        has_damping,
        mass: lump.mass,
        inertia: lump.inertia,
        damping_alpha,
        element_nodal_mass: lump.element_nodal_mass,
        laws,
        materials,
        blocks,
        slab_start,
        gather,
        mgather,
        slots,
        rigid,
        rigid_of_node,
        ties,
        equations,
        contact,
        warnings,
        x0,
    };
    let state = super::initial_state(&engine, model);
    Ok((engine, state))
}

/// Nodes that start inside a master surface would be thrown out by the penalty force at
/// the first increment: they are reported (node and depth) and the deck is rejected, never
/// run with a silent jump.
fn reject_initial_overclosures(
    model: &Model,
    contact: &crate::contact::ContactSet,
    x0: &[[f64; 3]],
) -> Result<(), DeckError> {
    let over = crate::contact::coupling::initial_overclosures(contact, x0);
    let Some(&(_, _, pair)) = over.first() else {
        return Ok(());
    };
    let cp = &model.contact_pairs[pair];
    let list: Vec<String> = over
        .iter()
        .filter(|o| o.2 == pair)
        .take(10)
        .map(|&(n, depth, _)| format!("{} by {depth:.3e}", model.node_name(n)))
        .collect();
    let count = over.iter().filter(|o| o.2 == pair).count();
    Err(err(
        &cp.origin,
        format!(
            "contact pair {}: {count} slave point(s) start inside the master surface ({}{}); move them onto the surface (railfe does not adjust initial overclosures)",
            cp.name,
            list.join(", "),
            if count > list.len() { ", ..." } else { "" }
        ),
    ))
}

/// What the deck reader accepts but the time loop cannot apply is refused here, never
/// silently dropped: bolts whose elements have no internal force of their own (beams or
/// connectors moving with a rigid body), checked once the element slots are known.
fn refuse_unsupported(
    model: &Model,
    blocks: &[Box<dyn super::block::Block>],
    slots: &[Option<Slot>],
) -> Result<(), DeckError> {
    for b in model.steps.iter().flat_map(|s| &s.bolt_loads) {
        for &e in &b.elements {
            let bolt_slot = slots[e].is_some_and(|s| {
                matches!(
                    blocks[s.block as usize].element_type(),
                    ElementType::B21 | ElementType::B31 | ElementType::SPRINGA
                )
            });
            if !bolt_slot {
                return Err(err(
                    &b.origin,
                    format!(
                        "*Bolt Load {}: element {} ({}) cannot be pretensioned: a bolt is made of B21, B31 or SPRINGA elements outside rigid bodies",
                        b.name,
                        model.element_name(e),
                        model.elements[e].etype.name()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Rigid bodies take over the mass of their nodes; the nodes then move with the body.
fn rigid_bodies(
    model: &Model,
    x0: &[[f64; 3]],
    planar: bool,
    lump: &mut Lumping,
) -> Result<(Vec<RigidBody>, Vec<Option<u32>>), DeckError> {
    let mut owner: Vec<Option<u32>> = vec![None; x0.len()];
    let mut bodies = Vec::new();
    let constraints = rigid_constraints(model, planar)?;
    for (bi, rb) in model.rigid_bodies.iter().chain(&constraints).enumerate() {
        let r = rb.ref_node;
        let mut members = rb.nodes.clone();
        members.retain(|&n| n != r);
        members.sort_unstable();
        members.dedup();
        for &n in members.iter().chain(std::iter::once(&r)) {
            if let Some(other) = owner[n] {
                return Err(err(
                    &rb.origin,
                    format!(
                        "node {} belongs to two rigid constraints (rigid bodies, kinematic couplings or MPCs; numbers {} and {} in deck order): a node can move with one only",
                        model.node_name(n),
                        other + 1,
                        bi + 1
                    ),
                ));
            }
            owner[n] = Some(bi as u32);
        }
        let mut props = MassProperties::ZERO;
        props.add_point(lump.mass[r], [0.0; 3], lump.rotary[r]);
        let mut offsets = Vec::with_capacity(members.len());
        for &n in &members {
            let off: [f64; 3] = std::array::from_fn(|k| x0[n][k] - x0[r][k]);
            let j = lump.rotary[n];
            props.add_point(lump.mass[n], off, j);
            offsets.push(off);
        }
        // Rotary inertia of nodes with beams attached (not ROTARYI) joins the body as
        // isotropic point inertia about each node.
        for &n in members.iter().chain(std::iter::once(&r)) {
            let extra = lump.inertia[n];
            let j = lump.rotary[n];
            let beam_part = [
                extra[0] - j[0],
                extra[1] - j[1],
                extra[2] - j[2],
                0.0,
                0.0,
                0.0,
            ];
            if beam_part.iter().any(|&v| v > 0.0) {
                props.add_point(0.0, [0.0; 3], beam_part);
            }
            lump.mass[n] = 0.0;
            lump.inertia[n] = [0.0; 3];
        }
        // ABAQUS/Explicit accepts a massless body whose motion is prescribed in full: it
        // never needs its mass (its accelerations are the prescribed ones).
        if props.mass <= 0.0 && !fully_prescribed(model, r, planar) {
            return Err(err(
                &rb.origin,
                format!(
                    "rigid body with reference node {} has no mass: put a *Mass on its reference node, or prescribe all its dofs",
                    model.node_name(r)
                ),
            ));
        }
        bodies.push(RigidBody {
            ref_node: r,
            nodes: members.iter().map(|&n| n as u32).collect(),
            offsets,
            props,
            planar,
        });
    }
    Ok((bodies, owner))
}

/// Whether every dof of a rigid body's reference node (1, 2, 6 in planar models, 1-6 in
/// 3D) is prescribed at model level or in every step.
fn fully_prescribed(model: &Model, node: usize, planar: bool) -> bool {
    let dofs: &[u8] = if planar {
        &[1, 2, 6]
    } else {
        &[1, 2, 3, 4, 5, 6]
    };
    let held = |list: &[crate::model::Boundary], d: u8| {
        list.iter()
            .any(|b| b.nodes.contains(&node) && b.first_dof <= d && b.last_dof >= d)
    };
    dofs.iter().all(|&d| {
        held(&model.boundaries, d)
            || (!model.steps.is_empty() && model.steps.iter().all(|s| held(&s.boundaries, d)))
    })
}

/// Kinematic couplings on all dofs and BEAM/TIE MPCs make their nodes move rigidly with a
/// reference node: they are rigid bodies without rigid elements.
fn rigid_constraints(
    model: &Model,
    planar: bool,
) -> Result<Vec<crate::model::RigidBody>, DeckError> {
    let mut out = Vec::new();
    let needed: &[u8] = if planar {
        &[1, 2, 6]
    } else {
        &[1, 2, 3, 4, 5, 6]
    };
    for c in &model.couplings {
        if let Some(d) = needed.iter().find(|d| !c.dofs.contains(d)) {
            return Err(err(
                &c.origin,
                format!(
                    "*Coupling {}: *Kinematic leaves dof {d} free; railfe couples all dofs of the model ({:?}) only",
                    c.name, needed
                ),
            ));
        }
        let surface = model
            .surfaces
            .get(&c.surface.to_ascii_uppercase())
            .ok_or_else(|| {
                err(
                    &c.origin,
                    format!("*Coupling {}: surface {} is not defined", c.name, c.surface),
                )
            })?;
        out.push(crate::model::RigidBody {
            ref_node: c.ref_node,
            nodes: surface_nodes(model, surface),
            elements: Vec::new(),
            origin: c.origin.clone(),
        });
    }
    for m in &model.mpcs {
        // BEAM: a rigid link; TIE: equal displacements and rotations (coincident nodes).
        out.push(crate::model::RigidBody {
            ref_node: m.master,
            nodes: vec![m.slave],
            elements: Vec::new(),
            origin: m.origin.clone(),
        });
    }
    Ok(out)
}

/// The nodes of a surface: its nodes, or the nodes of its element faces.
pub fn surface_nodes(model: &Model, surface: &crate::model::Surface) -> Vec<usize> {
    use crate::model::SurfaceKind;
    let mut nodes = match &surface.kind {
        SurfaceKind::Node(n) => n.clone(),
        SurfaceKind::Element(faces) => faces
            .iter()
            .flat_map(|&(e, face)| {
                let el = &model.elements[e];
                let local: Vec<usize> = match el.etype {
                    ElementType::C3D8R | ElementType::C3D8 => hex8::face_nodes(face)
                        .map(|f| f.to_vec())
                        .unwrap_or_default(),
                    ElementType::CPS4R => quad4::edge_nodes(face)
                        .map(|f| f.to_vec())
                        .unwrap_or_default(),
                    _ => (0..el.nodes.len()).collect(),
                };
                local.into_iter().map(|i| el.nodes[i]).collect::<Vec<_>>()
            })
            .collect(),
    };
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// A node that carries stiffness but no mass cannot be integrated explicitly unless all
/// its translations are prescribed in every step.
fn check_masses(
    model: &Model,
    lump: &Lumping,
    rigid_of_node: &[Option<u32>],
    tied: &[u32],
    slots: &[Option<Slot>],
    equations: &super::equation::EquationSet,
) -> Result<(), DeckError> {
    let mut connected: Vec<Option<usize>> = vec![None; model.nodes.len()];
    for (e, el) in model.elements.iter().enumerate() {
        if slots[e].is_some() {
            for &n in &el.nodes {
                connected[n].get_or_insert(e);
            }
        }
    }
    let fixed = |n: usize, b: &crate::model::Boundary| {
        b.nodes.contains(&n) && b.first_dof <= 1 && b.last_dof >= 3
    };
    let fixed_2d = |n: usize, b: &crate::model::Boundary| {
        b.nodes.contains(&n) && b.first_dof <= 1 && b.last_dof >= 2
    };
    let planar = model.is_planar();
    for (n, e) in connected.iter().enumerate() {
        let Some(e) = *e else { continue };
        if lump.mass[n] > 0.0 || rigid_of_node[n].is_some() || tied.contains(&(n as u32)) {
            continue;
        }
        let held = |list: &[crate::model::Boundary]| {
            list.iter()
                .any(|b| if planar { fixed_2d(n, b) } else { fixed(n, b) })
        };
        let always_held = held(&model.boundaries)
            || (!model.steps.is_empty() && model.steps.iter().all(|s| held(&s.boundaries)));
        // Dof by dof: a translation an equation gives mass to (or eliminates, with a
        // massive master), or one that every step prescribes.
        let dof_held = |d: u8| {
            let one = |b: &crate::model::Boundary| {
                b.nodes.contains(&n) && b.first_dof <= d && b.last_dof >= d
            };
            model.boundaries.iter().any(one)
                || (!model.steps.is_empty()
                    && model.steps.iter().all(|s| s.boundaries.iter().any(one)))
        };
        let by_equations = !equations.is_empty()
            && (1..=if planar { 2u8 } else { 3 }).all(|d| {
                dof_held(d)
                    || ((equations.master(n, (d - 1) as usize).is_some()
                        || equations.dependent_index(n, (d - 1) as usize).is_some())
                        && equations.effective_mass(n, (d - 1) as usize, &lump.mass, &lump.inertia)
                            > 0.0)
            });
        if !always_held && !by_equations {
            return Err(err(
                &model.elements[e].origin,
                format!(
                    "node {} of element {} has stiffness but no mass: give it a *Mass, a material density, or fix its translations",
                    model.node_name(n),
                    model.element_name(e)
                ),
            ));
        }
    }
    Ok(())
}
