//! Malformed decks: each must fail with a message naming the file, the line and what is
//! wrong (never a panic).

use railfe::deck::reader::{read_file, read_str};
use std::path::PathBuf;

/// Read `deck` as `bad.inp`; it must fail at `line` with `fragment` in the message.
#[track_caller]
fn fails(deck: &str, line: usize, fragment: &str) -> railfe::DeckError {
    let e = match read_str(deck, "bad.inp") {
        Ok(_) => panic!("deck was accepted, expected an error containing '{fragment}'"),
        Err(e) => e,
    };
    assert_eq!(e.origin.file, "bad.inp", "{e}");
    assert_eq!(e.origin.line, line, "{e}");
    assert!(
        e.message.contains(fragment),
        "message: {e}\nexpected: {fragment}"
    );
    e
}

const NODES: &str = "\
*Node
1, 0., 0.
2, 1., 0.
3, 1., 1.
4, 0., 1.
";

/// NODES, one CPS4R in set Q with a section of material M (lines 1-8).
const QUAD: &str = "\
*Node
1, 0., 0.
2, 1., 0.
3, 1., 1.
4, 0., 1.
*Element, type=CPS4R, elset=Q
1, 1, 2, 3, 4
*Solid Section, elset=Q, material=M
";

const STEEL: &str = "\
*Material, name=M
*Density
7800.
*Elastic
2.1e11, 0.3
";

#[test]
fn unknown_keyword_lists_the_supported_ones() {
    let e = fails(
        &format!("{NODES}*Gizmo Section, elset=C\nBEAM\n"),
        6,
        "unknown or unsupported keyword (supported: *Amplitude",
    );
    assert!(e.message.contains("*Solid Section"));
    assert_eq!(e.keyword.as_deref(), Some("*Gizmo Section"));
    assert!(e
        .to_string()
        .starts_with("bad.inp:6: *Gizmo Section: unknown or unsupported keyword"));
    // an ABAQUS keyword railfe knows but does not implement says why
    fails(
        &format!("{NODES}*Connector Section, elset=C\nBEAM\n"),
        6,
        "*Connector Section is not supported: connector elements are not implemented",
    );
}

#[test]
fn unsupported_element_type_names_the_supported_types() {
    fails(
        &format!("{NODES}*Element, type=S4R\n1, 1, 2, 3, 4\n"),
        6,
        "element type S4R is not supported (supported: C3D8R, C3D8, CPS4R, B21, B31, SPRINGA",
    );
}

#[test]
fn wrong_node_count() {
    fails(
        &format!("{NODES}*Element, type=CPS4R\n1, 1, 2, 3, 4\n2, 1, 2, 3\n"),
        8,
        "element 2: type CPS4R needs 4 nodes, 3 given",
    );
}

#[test]
fn malformed_number_names_field_and_text() {
    fails(
        "*Node\n1, 0., 0.\n2, 1.0x, 0.\n",
        3,
        "field 2 (x): expected a number, read '1.0x'",
    );
}

#[test]
fn missing_set() {
    fails(
        &format!("{NODES}*Element, type=CPS4R, elset=Q\n1, 1, 2, 3, 4\n*Solid Section, elset=Nope, material=M\n"),
        8,
        "undefined element set 'Nope'",
    );
}

#[test]
fn undefined_material_points_to_the_section() {
    fails(
        &format!("{QUAD}*Material, name=Concrete\n*Density\n2500.\n*Elastic\n3.5e10, 0.2\n"),
        8,
        "undefined material 'M'",
    );
}

#[test]
fn material_without_density_points_to_the_section() {
    fails(
        &format!("{QUAD}*Material, name=M\n*Elastic\n2.1e11, 0.3\n"),
        8,
        "material 'M' has no *Density",
    );
}

#[test]
fn duplicate_node_label() {
    fails(
        "*Node\n1, 0., 0.\n2, 1., 0.\n2, 2., 0.\n",
        4,
        "duplicate node label 2",
    );
}

#[test]
fn duplicate_element_label() {
    fails(
        &format!(
            "{NODES}*Element, type=CPS4R\n1, 1, 2, 3, 4\n*Element, type=CPS4R\n1, 1, 2, 3, 4\n"
        ),
        9,
        "duplicate element label 1",
    );
}

#[test]
fn element_with_undefined_node() {
    fails(
        &format!("{NODES}*Element, type=CPS4R\n1, 1, 2, 3, 9\n"),
        7,
        "element 1 refers to undefined node 9",
    );
}

#[test]
fn flow_stress_ratio_out_of_range() {
    fails(
        &format!("{QUAD}*Material, name=M\n*Drucker Prager\n45., 0.7, 15.\n"),
        11,
        "flow stress ratio K = 0.7 is outside [0.778, 1]",
    );
}

#[test]
fn negative_friction_angle() {
    fails(
        &format!("{QUAD}*Material, name=M\n*Drucker Prager\n-5., 0.9, 0.\n"),
        11,
        "friction angle beta = -5 degrees: must lie in [0, 90)",
    );
}

#[test]
fn non_increasing_hardening_table() {
    fails(
        &format!(
            "{QUAD}{STEEL}*Drucker Prager\n45., 0.8, 15.\n*Drucker Prager Hardening\n4e5, 0.\n5e5, 0.02\n6e5, 0.02\n"
        ),
        19,
        "plastic strain must increase strictly down the table: 0.02 follows 0.02",
    );
}

#[test]
fn drucker_prager_hardening_needs_drucker_prager() {
    fails(
        &format!("{QUAD}{STEEL}*Drucker Prager Hardening\n4e5, 0.\n"),
        14,
        "must follow a *Drucker Prager in the same material",
    );
}

#[test]
fn plastic_table_must_start_at_zero_strain() {
    fails(
        &format!("{QUAD}{STEEL}*Plastic\n250e6, 0.01\n"),
        15,
        "the first plastic strain must be 0",
    );
}

#[test]
fn unknown_parameter_lists_the_allowed_ones() {
    fails(
        &format!("{NODES}*Element, type=CPS4R, elset=Q\n1, 1, 2, 3, 4\n*Solid Section, elset=Q, material=M, orientation=Ori\n"),
        8,
        "unknown parameter 'orientation' (allowed: elset, material, controls)",
    );
}

#[test]
fn bad_parameter_value_lists_the_options() {
    fails(
        &format!("{QUAD}*Material, name=M\n*Elastic, type=ORTHOTROPIC\n1., 2.\n"),
        10,
        "type=ORTHOTROPIC is not supported (expected one of: ISOTROPIC)",
    );
}

#[test]
fn unsupported_output_variable_is_skipped_with_a_warning() {
    // ABAQUS skips a request it cannot write and warns; so does railfe (the rest is kept).
    let m = read_str(
        &format!(
            "{QUAD}{STEEL}*Step\n*Dynamic, Explicit\n, 0.1\n*Output, field\n*Element Output, directions=YES\nMISES, EVE, S\n*End Step\n"
        ),
        "bad.inp",
    )
    .unwrap();
    assert_eq!(
        m.steps[0].field_outputs[0].element[0].variables,
        vec!["MISES", "S"]
    );
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(
        m.warnings[0].starts_with(
            "bad.inp:18: *Element Output: EVE not available in railfe, skipped (available: S, S11"
        ),
        "{}",
        m.warnings[0]
    );
    // a request with nothing at all is still an error
    fails(
        &format!("{QUAD}{STEEL}*Step\n*Dynamic, Explicit\n, 0.1\n*Output, field\n*Element Output\n*End Step\n"),
        18,
        "no output variables given",
    );
}

#[test]
fn missing_include_file_names_the_include_line() {
    fails(
        &format!("{NODES}*Include, input=no/such/mesh.inp\n"),
        6,
        "cannot read include file 'no/such/mesh.inp'",
    );
}

#[test]
fn error_inside_an_include_names_the_included_file_and_its_line() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/decks");
    let e = read_file(&dir.join("bad_include.inp")).unwrap_err();
    assert!(e.origin.file.ends_with("include/bad_nodes.inp"), "{e}");
    assert_eq!(e.origin.line, 3, "{e}");
    assert!(
        e.message
            .contains("field 3 (y): expected a number, read 'zero'"),
        "{e}"
    );
}

#[test]
fn data_line_before_any_keyword() {
    fails("** comment\n1, 0., 0.\n*Node\n", 2, "before any keyword");
}

#[test]
fn step_without_dynamic() {
    fails(
        &format!("{QUAD}{STEEL}*Step, name=Quiet\n*Boundary\n1, 1, 2\n*End Step\n"),
        14,
        "step 'Quiet' has no procedure (*Dynamic, Explicit or *Frequency)",
    );
}

#[test]
fn end_step_without_step() {
    fails(
        &format!("{QUAD}{STEEL}*End Step\n"),
        14,
        "*End Step without *Step",
    );
}

#[test]
fn unterminated_part_and_step() {
    fails(
        "*Part, name=Rail\n*Node\n1, 0., 0.\n",
        1,
        "unterminated *Part 'Rail'",
    );
    fails(
        &format!("{QUAD}{STEEL}*Step, name=Open\n*Dynamic, Explicit\n, 0.1\n"),
        14,
        "unterminated *Step 'Open'",
    );
}

#[test]
fn element_without_section() {
    fails(
        &format!("{NODES}*Element, type=CPS4R\n1, 1, 2, 3, 4\n{STEEL}"),
        7,
        "element 1 (CPS4R) has no section or property (expected a *Solid Section)",
    );
}

#[test]
fn beam_section_on_a_continuum_element() {
    fails(
        &format!("{NODES}*Element, type=CPS4R, elset=Q\n1, 1, 2, 3, 4\n*Beam Section, elset=Q, material=M, section=RECT\n0.1, 0.2\n"),
        8,
        "element 1 is a CPS4R element: a beam section applies to B21, B31 elements only",
    );
}

#[test]
fn undefined_amplitude() {
    fails(
        &format!("{QUAD}{STEEL}*Step\n*Dynamic, Explicit\n, 0.1\n*Cload, amplitude=Ramp\n1, 2, -1.\n*End Step\n"),
        17,
        "undefined amplitude 'Ramp'",
    );
}

#[test]
fn stiffness_proportional_damping_is_refused() {
    fails(
        &format!("{QUAD}{STEEL}*Damping, alpha=1., beta=1e-5\n"),
        14,
        "only mass-proportional damping (alpha) is implemented",
    );
}

#[test]
fn direct_user_control_needs_the_increment() {
    fails(
        &format!("{QUAD}{STEEL}*Step\n*Dynamic, Explicit, direct user control\n, 0.1\n*End Step\n"),
        16,
        "field 1 (fixed time increment (direct user control)) is missing",
    );
}

#[test]
fn implicit_dynamic_is_refused() {
    fails(
        &format!("{QUAD}{STEEL}*Step\n*Dynamic\n1e-3, 0.1\n*End Step\n"),
        15,
        "only *Dynamic, Explicit is supported",
    );
}

#[test]
fn boundary_dof_out_of_range_and_missing_node_set() {
    let step = format!("{QUAD}{STEEL}*Step\n*Dynamic, Explicit\n, 0.1\n");
    fails(
        &format!("{step}*Boundary\n1, 7\n*End Step\n"),
        18,
        "field 2 (degree of freedom): expected 1 to 6, read '7'",
    );
    fails(
        &format!("{step}*Boundary\nBase, ENCASTRE\n*End Step\n"),
        18,
        "undefined node set 'Base'",
    );
}

#[test]
fn model_data_inside_a_step() {
    fails(
        &format!("{QUAD}{STEEL}*Step\n*Dynamic, Explicit\n, 0.1\n*Node\n9, 0., 0.\n*End Step\n"),
        17,
        "*Node is model data: it is not allowed inside a *Step",
    );
}

#[test]
fn material_property_outside_a_material() {
    fails(
        &format!("{QUAD}*Density\n7800.\n"),
        9,
        "*Density must follow a *Material",
    );
}

#[test]
fn undefined_part_in_instance() {
    fails(
        "*Assembly, name=A\n*Instance, name=Rail-1, part=Rail\n*End Instance\n*End Assembly\n",
        2,
        "undefined part 'Rail'",
    );
}

/// QUAD and STEEL, then surfaces A (edge S1) and B (edge S3) of the quad (lines 1-17).
fn contact_base() -> String {
    format!("{QUAD}{STEEL}*Surface, name=A\nQ, S1\n*Surface, name=B\nQ, S3\n")
}

/// A step around `body` (body starts at line 21 after `contact_base`).
fn in_step(body: &str) -> String {
    format!(
        "{}*Step\n*Dynamic, Explicit\n, 1.\n{body}*End Step\n",
        contact_base()
    )
}

#[test]
fn contact_pair_with_an_undefined_interaction() {
    // the source appendix's own line: IntProp-1 is not among its *Surface Interaction names
    let deck = format!(
        "{}*Surface Interaction, name=IntProp- between wheel and rail\n\
         *Contact Pair, interaction=IntProp-1, mechanical constraint=PENALTY, cpset=Int-1\nA, B\n",
        contact_base()
    );
    let e = fails(&deck, 19, "undefined surface interaction 'IntProp-1'");
    assert_eq!(e.keyword.as_deref(), Some("*Contact Pair"));
}

#[test]
fn contact_pair_with_a_missing_surface() {
    fails(
        &format!(
            "{}*Contact Pair, interaction=I, mechanical constraint=PENALTY\nA, Rail\n",
            contact_base()
        ),
        19,
        "undefined surface 'Rail' (master surface)",
    );
}

#[test]
fn node_based_master_surface_is_refused() {
    fails(
        &format!(
            "{}*Surface, name=N, type=NODE\n1\n*Tie, name=T\nA, N\n",
            contact_base()
        ),
        21,
        "master surface 'N' is node-based",
    );
}

#[test]
fn tabular_overclosure_must_increase() {
    fails(
        &format!(
            "{}*Surface Interaction, name=I\n*Surface Behavior, pressure-overclosure=TABULAR\n\
             0., 0.\n1e6, 2e-4\n2e6, 1e-4\n",
            contact_base()
        ),
        22,
        "overclosure must increase strictly down the table: 0.0001 follows 0.0002",
    );
}

#[test]
fn hertz_needs_a_constant_or_a_wheel_radius() {
    let base = format!("{}*Surface Interaction, name=I\n", contact_base());
    fails(
        &format!("{base}*Surface Behavior, pressure-overclosure=HERTZ\n"),
        19,
        "pressure-overclosure=HERTZ needs the Hertz constant C_H (N/m^1.5) on a data line, or wheel radius=R (m)",
    );
    fails(
        &format!("{base}*Surface Behavior, pressure-overclosure=HERTZ, wheel radius=0.46\n1e11\n"),
        20,
        "give the Hertz constant on the data line or wheel radius=, not both",
    );
    fails(
        &format!("{base}*Surface Behavior, wheel radius=0.46\n"),
        19,
        "wheel radius= applies to pressure-overclosure=HERTZ only",
    );
}

#[test]
fn friction_outside_a_surface_interaction() {
    // directly after a material (not an interaction), and after another keyword
    fails(
        &format!("{}*Friction\n0.3\n", contact_base()),
        18,
        "*Friction must follow a *Surface Interaction",
    );
    fails(
        &format!(
            "{}*Surface Interaction, name=I\n*Tie, name=T\nA, B\n*Friction\n0.3\n",
            contact_base()
        ),
        21,
        "*Friction must follow a *Surface Interaction",
    );
    fails(
        &format!(
            "{}*Surface Interaction, name=I\n*Friction, rough\n0.3\n",
            contact_base()
        ),
        19,
        "unknown parameter 'rough' (allowed: slip tolerance)",
    );
}

#[test]
fn unsupported_contact_output_variables() {
    // the source appendix's field line CFORCE, CSTRESS and history line CDISP, CFORCE,
    // CSTRESS: skipped with a warning; a history request with none railfe writes adds nothing
    let pair = "*Contact Pair, interaction=I, mechanical constraint=PENALTY, cpset=Int-1\nA, B\n";
    let base = format!("{}*Surface Interaction, name=I\n", contact_base());
    let step =
        |body: &str| format!("{base}*Step\n*Dynamic, Explicit\n, 1.\n{pair}{body}*End Step\n");
    let m = read_str(
        &step("*Output, field\n*Contact Output\nCFORCE, CSTRESS\n"),
        "bad.inp",
    )
    .unwrap();
    assert_eq!(
        m.steps[0].field_outputs[0].contact[0].variables,
        vec!["CFORCE"]
    );
    assert!(m.warnings.iter().any(|w| w.starts_with("bad.inp:25:")
        && w.contains("CSTRESS not available in railfe, skipped (available: CFORCE)")));
    let m = read_str(
        &step("*Output, history\n*Contact Output, cpset=Int-1\nCDISP, CFORCE, CSTRESS\n"),
        "bad.inp",
    )
    .unwrap();
    assert!(m.steps[0].history_outputs[0].contact.is_empty());
    assert!(m.warnings.iter().any(|w| w.starts_with("bad.inp:25:")
        && w.contains(
            "CDISP, CFORCE, CSTRESS not available in railfe, skipped (available: CFN, CFS, CPRESS, COPEN)"
        )));
    fails(
        &step("*Output, history\n*Contact Output, cpset=Int-9\nCFN\n"),
        25,
        "undefined contact pair set 'Int-9'",
    );
}

#[test]
fn kinematic_without_coupling_and_coupling_without_kinematic() {
    fails(
        &format!("{}*Kinematic\n1, 2\n", contact_base()),
        18,
        "*Kinematic must follow a *Coupling",
    );
    fails(
        &format!(
            "{}*Coupling, constraint name=C, ref node=1, surface=A\n*Tie, name=T\nA, B\n",
            contact_base()
        ),
        18,
        "coupling 'C' is not followed by *Kinematic",
    );
    fails(
        &format!(
            "{}*Nset, nset=Two\n1, 2\n*Coupling, constraint name=C, ref node=Two, surface=A\n*Kinematic\n",
            contact_base()
        ),
        20,
        "ref node: node set 'Two' has 2 nodes, one expected",
    );
}

#[test]
fn irregularity_table_must_increase() {
    fails(
        &format!(
            "{}*Rail Irregularity, type=TABLE\n0., 0., 1., -1e-4\n0.5, 0.\n",
            contact_base()
        ),
        20,
        "x must increase: 0.5 follows 1",
    );
    fails(
        &format!(
            "{}*Rail Irregularity, type=COSINE DIP, pair=WR\n0.002, 0.5, 1.\n",
            contact_base()
        ),
        18,
        "pair=WR: undefined contact pair or cpset",
    );
}

#[test]
fn pre_tension_section_checks() {
    fails(
        &format!(
            "{}*Pre-tension Section, element=1, node=1\n",
            contact_base()
        ),
        18,
        "element 1 is a CPS4R element: a pre-tension section element= is a bolt of B21, B31 or SPRINGA elements",
    );
    fails(
        &in_step("*Pre-tension Section, element=1, node=1\n"),
        21,
        "*Pre-tension Section is model data: give it before the first *Step",
    );
}

#[test]
fn bolt_load_checks() {
    fails(
        &in_step("*Bolt Load, name=B, elset=Q\n1e5\n"),
        21,
        "element 1 is a CPS4R element: a bolt is made of B21, B31 or SPRINGA elements",
    );
    fails(
        &format!("{}*Bolt Load, name=B, elset=Q\n1e5\n", contact_base()),
        18,
        "*Bolt Load is step data: it must be inside a *Step",
    );
}

#[test]
fn friction_above_one_is_read_with_a_warning() {
    // not an error: ABAQUS does not bound mu (the source's sleeper-ballast line reads 30.)
    let deck = format!(
        "{}*Surface Interaction, name=I\n*Friction\n30.,\n",
        contact_base()
    );
    let m = read_str(&deck, "ok.inp").unwrap();
    assert_eq!(m.interactions[0].friction, 30.0);
    assert!(m
        .warnings
        .iter()
        .any(|w| w.starts_with("ok.inp:20:") && w.contains("mu = 30 is unusual")));
}

/// railfe never panics on user input: every prefix of the source-like deck, and the deck
/// with any one line removed or garbled, reads to a model or to an error.
#[test]
fn truncated_or_damaged_decks_never_panic() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/decks/source_2d.inp");
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut errors = 0;
    for n in 0..lines.len() {
        let prefix = lines[..n].join("\n");
        let removed = [&lines[..n], &lines[n + 1..]].concat().join("\n");
        let garbled = lines
            .iter()
            .enumerate()
            .map(|(i, l)| {
                if i == n {
                    l.replace(',', ",\"x,")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        for deck in [prefix, removed, garbled] {
            if let Err(e) = read_str(&deck, "damaged.inp") {
                assert!(e.origin.line <= lines.len(), "{e}");
                errors += 1;
            }
        }
    }
    // most damaged decks must be refused (a removed comment line is harmless)
    assert!(errors > lines.len(), "only {errors} errors");
}

#[test]
fn frequency_step_checks() {
    fails(
        &format!("{}*Step\n*Frequency\n0,\n*End Step\n", contact_base()),
        20,
        "number of eigenvalues must be at least 1, read 0",
    );
    fails(
        &format!(
            "{}*Step\n*Frequency\n5, 100., 50.\n*End Step\n",
            contact_base()
        ),
        20,
        "maximum frequency 50 is not above the minimum 100",
    );
    fails(
        &in_step("*Frequency\n5,\n"),
        21,
        "a step takes one procedure (*Dynamic or *Frequency)",
    );
}

#[test]
fn a_coordinate_beyond_any_model_is_refused_with_its_line() {
    // 1e155 m made the rigid body's inertia overflow and its SVD spin (issue 14).
    fails(
        "*Heading\nfar\n*Node\n1, 0, 0, 0\n2, 1e155, 0, 0\n",
        5,
        "node 2: coordinate 1e155 is beyond",
    );
}

#[test]
fn a_rigid_segment_of_no_length_is_refused_with_its_line() {
    // Two coincident nodes: the R2D2 has no normal and a wheel shaped by it falls through
    // the rail (issue 14). The reader accepts it; preparing the engine refuses it at its
    // data line (12).
    let deck = format!(
        "*Heading\nseg\n{NODES}10, 0.5, 2.\n11, 0.5, 2.\n12, 0.5, 2.5\n*Element, type=R2D2, elset=W\n5, 10, 11\n*Element, type=MASS, elset=WM\n6, 12\n*Mass, elset=WM\n100.\n*Rigid Body, ref node=12, elset=W\n*Step\n*Dynamic, Explicit\n, 1e-3\n*End Step\n"
    );
    let model = read_str(&deck, "bad.inp").unwrap();
    let e = match railfe::engine::prepare(&model) {
        Ok(_) => panic!("a zero-length rigid segment was accepted"),
        Err(e) => e,
    };
    assert_eq!(
        (e.origin.file.as_str(), e.origin.line),
        ("bad.inp", 12),
        "{e}"
    );
    assert!(e.message.contains("R2D2) has no length"), "{e}");
    // One node moved by 1 mm: accepted.
    let moved = deck.replace("11, 0.5, 2.\n", "11, 0.501, 2.\n");
    let model = read_str(&moved, "bad.inp").unwrap();
    assert!(railfe::engine::prepare(&model).is_ok());
}
