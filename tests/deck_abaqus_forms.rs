//! Valid ABAQUS that decks written by ABAQUS/CAE (and by hand for ABAQUS) contain, read as
//! ABAQUS reads it (issue 15), and the requests railfe cannot honour, skipped with one
//! warning naming the line. Expected values are the ones written in the decks (exact) or
//! follow from the element numbering by hand (face lists).

use railfe::deck::reader::{read_file, read_str};
use railfe::model::*;

fn read(deck: &str) -> Model {
    read_str(deck, "forms.inp").unwrap_or_else(|e| panic!("{e}"))
}

#[track_caller]
fn fails(deck: &str, line: usize, fragment: &str) {
    match read_str(deck, "forms.inp") {
        Ok(_) => panic!("deck was accepted, expected an error containing '{fragment}'"),
        Err(e) => {
            assert_eq!(e.origin.line, line, "{e}");
            assert!(
                e.message.contains(fragment),
                "message: {e}\nexpected: {fragment}"
            );
        }
    }
}

/// The warnings that start with `forms.inp:<line>:`.
fn warnings_at(m: &Model, line: usize) -> Vec<&String> {
    let prefix = format!("forms.inp:{line}:");
    m.warnings
        .iter()
        .filter(|w| w.starts_with(&prefix))
        .collect()
}

/// Two C3D8R bricks side by side along x (x = 0..1 and 1..2), nodes numbered
/// 1-6 at z = 0 (y = 0: 1, 2, 3; y = 1: 4, 5, 6) and 7-12 at z = 1; lines 1-18.
const TWO_BRICKS: &str = "\
*Node
1, 0., 0., 0.
2, 1., 0., 0.
3, 2., 0., 0.
4, 0., 1., 0.
5, 1., 1., 0.
6, 2., 1., 0.
7, 0., 0., 1.
8, 1., 0., 1.
9, 2., 0., 1.
10, 0., 1., 1.
11, 1., 1., 1.
12, 2., 1., 1.
*Element, type=C3D8R, elset=Bricks
1, 1, 2, 5, 4, 7, 8, 11, 10
2, 2, 3, 6, 5, 8, 9, 12, 11
*Elset, elset=Left
1
";

const STEEL: &str = "*Material, name=Steel\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n";

fn step(body: &str) -> String {
    format!("*Step, name=S\n*Dynamic, Explicit\n, 1e-3\n{body}*End Step\n")
}

#[test]
fn bare_nlgeom_means_yes_with_the_small_strain_warning() {
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Step, inc=1000, nlgeom\n*Dynamic, Explicit\n, 1e-3\n*End Step\n"
    ));
    assert!(m.steps[0].nlgeom);
    let w = warnings_at(&m, 25);
    assert_eq!(w.len(), 1, "{:?}", m.warnings);
    assert!(w[0].contains("small-strain"), "{}", w[0]);
}

#[test]
fn dynamic_explicit_field_4_is_the_maximum_increment() {
    // CalculiX's contact15 line: initial increment 1e-8 (ignored), period 5e-6, blank,
    // maximum increment 2.5e-8.
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Step\n*Dynamic, Explicit\n1.E-8,5.E-6,,2.5E-8\n*End Step\n"
    ));
    let e = &m.steps[0].explicit;
    assert_eq!(e.time_period, 5e-6);
    assert_eq!(e.max_increment, Some(2.5e-8));
    assert_eq!(e.fixed_increment, None);
    assert!(warnings_at(&m, 27)[0].contains("field 1 ignored"));
    // without field 4: no limit
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}{}",
        step("")
    ));
    assert_eq!(m.steps[0].explicit.max_increment, None);
    fails(
        &format!("{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Step\n*Dynamic, Explicit\n, 1., , -1.\n*End Step\n"),
        27,
        "maximum time increment must be positive, read -1",
    );
}

fn faces(m: &Model, name: &str) -> Vec<(u64, u8)> {
    match &m.surfaces[name].kind {
        SurfaceKind::Element(f) => f.iter().map(|&(e, s)| (m.elements[e].label, s)).collect(),
        k => panic!("{k:?}"),
    }
}

#[test]
fn element_surface_without_face_is_the_exposed_faces() {
    // ABAQUS face numbering of a brick (1-2-3-4 bottom, 5-6-7-8 top): S1 = 1234, S2 = 5678,
    // S3 = 1265, S4 = 2376, S5 = 3487, S6 = 4158. Brick 1's S4 (nodes 2, 5, 11, 8) is brick
    // 2's S6: shared, so not exposed. Each brick keeps its five other faces.
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}\
         *Surface, type=ELEMENT, name=Outside\nBricks,\n\
         *Surface, name=LeftOnly\nLeft\n\
         *Surface, name=Mixed\n2, S4\n1\n"
    ));
    assert_eq!(
        faces(&m, "OUTSIDE"),
        vec![
            (1, 1),
            (1, 2),
            (1, 3),
            (1, 5),
            (1, 6),
            (2, 1),
            (2, 2),
            (2, 3),
            (2, 4),
            (2, 5)
        ]
    );
    // Exposed means on the outside of the model: the face brick 1 shares with brick 2 is
    // left out even when the set holds brick 1 alone.
    assert_eq!(
        faces(&m, "LEFTONLY"),
        vec![(1, 1), (1, 2), (1, 3), (1, 5), (1, 6)]
    );
    assert_eq!(
        faces(&m, "MIXED"),
        vec![(1, 1), (1, 2), (1, 3), (1, 5), (1, 6), (2, 4)]
    );
}

#[test]
fn quad_surface_without_face_is_its_free_edges_and_beams_still_need_one() {
    // Two CPS4R squares sharing the edge 2-5: quad 1's S2 (2-5) is quad 2's S4 (5-2).
    let deck = "\
*Node
1, 0., 0.
2, 1., 0.
3, 2., 0.
4, 0., 1.
5, 1., 1.
6, 2., 1.
*Element, type=CPS4R, elset=Q
1, 1, 2, 5, 4
2, 2, 3, 6, 5
*Element, type=B21, elset=Beam
3, 4, 5
*Solid Section, elset=Q, material=Steel
*Beam Section, elset=Beam, material=Steel, section=RECT
0.1, 0.1
*Material, name=Steel
*Density
7800.
*Elastic
2.1e11, 0.3
";
    let m = read(&format!("{deck}*Surface, name=Rim\nQ\n"));
    assert_eq!(
        faces(&m, "RIM"),
        vec![(1, 1), (1, 3), (1, 4), (2, 1), (2, 2), (2, 3)]
    );
    fails(
        &format!("{deck}*Surface, name=Top\nBeam\n"),
        22,
        "field 2 (face identifier) is missing: B21 element 3 needs one (SPOS, SNEG)",
    );
}

#[test]
fn step_description_line() {
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Step, name=Impact\nImpact of the bar, 1 ms\n*Dynamic, Explicit\n, 1e-3\n*End Step\n"
    ));
    assert_eq!(m.steps[0].description, "Impact of the bar, 1 ms");
    fails(
        &format!("{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Step\none\ntwo\n*Dynamic, Explicit\n, 1e-3\n*End Step\n"),
        27,
        "too many data lines (at most 1 expected)",
    );
}

#[test]
fn keyword_and_parameter_names_without_blanks_or_abbreviated() {
    // As deck 07 of ../shared/realdecks writes them, and abbreviations the syntax rules
    // allow.
    let m = read(&format!(
        "{TWO_BRICKS}*SOLIDSECTION, ELSET=Bricks, MAT=Steel\n*MATERIAL,NAME=Steel\n*DENS\n7800.\n*Elastic\n2.1e11, 0.3\n\
         *STEP\n*DYNAMIC,EXPLICIT\n,1.0\n\
         *OUTPUT, FIELD, OP=ADD, NUMBER INTERVAL=10, TIMEMARKS=NO\n*NODE OUTPUT\nU,\n\
         *OUTPUT,HISTORY,VARIABLE=PRESEL,TIMEINT=0.5\n\
         *Output, history, time int=0.25\n*Node Output\nU\n\
         *ENDSTEP\n"
    ));
    let s = &m.steps[0];
    assert_eq!(
        s.field_outputs[0].interval,
        OutputInterval::NumberInterval(10)
    );
    assert_eq!(
        s.history_outputs[0].interval,
        OutputInterval::TimeInterval(0.5)
    );
    assert_eq!(s.history_outputs[0].energy.len(), 9);
    assert_eq!(
        s.history_outputs[1].interval,
        OutputInterval::TimeInterval(0.25)
    );
    assert_eq!(m.materials[0].density, Some(7800.0));
    // a name that fits several keywords or parameters is refused with the candidates
    fails(
        &format!("{TWO_BRICKS}*End\n"),
        19,
        "keyword *End is ambiguous: it abbreviates",
    );
    fails(
        &format!(
            "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}{}",
            step("*Output, history, time=0.5\n")
        ),
        28,
        "parameter 'time' is ambiguous: it abbreviates time interval, time marks",
    );
}

/// A steel cantilever of two bricks fixed at x = 0 (lines 1-24).
fn cantilever() -> String {
    format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Nset, nset=Fixed\n1, 4, 7, 10\n*Boundary\nFixed, ENCASTRE\n"
    )
}

#[test]
fn frequency_step_as_abaqus_cae_writes_it() {
    let m = read(&format!(
        "{}*Step, name=Modes, nlgeom=NO, perturbation\n\
         *Frequency, eigensolver=Lanczos, sim, acoustic coupling=on, normalization=displacement\n\
         10, , , , ,\n*End Step\n",
        cantilever()
    ));
    let f = m.steps[0].frequency.as_ref().unwrap();
    assert_eq!(f.num_eigen, 10);
    assert_eq!(
        (f.min_frequency, f.max_frequency, f.shift),
        (None, None, None)
    );
    let w = warnings_at(&m, 30);
    assert_eq!(w.len(), 1, "{:?}", m.warnings);
    assert!(w[0].contains("normalization=DISPLACEMENT"), "{}", w[0]);
    // perturbation does not make an explicit dynamic step
    fails(
        &format!(
            "{}*Step, name=P, perturbation\n*Dynamic, Explicit\n, 1.\n*End Step\n",
            cantilever()
        ),
        29,
        "perturbation marks a linear perturbation step",
    );
}

#[test]
fn friction_slip_tolerance_is_accepted() {
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Surface Interaction, name=IntProp-1\n*Friction, slip tolerance=0.005\n0.3,\n"
    ));
    assert_eq!(m.interactions[0].friction, 0.3);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn section_controls_hourglass_scale_and_the_rest_warned() {
    let deck = |controls: &str| {
        format!(
            "{TWO_BRICKS}*Solid Section, elset=Bricks, controls=EC-1, material=Steel\n,\n{STEEL}{controls}"
        )
    };
    // ABAQUS/CAE's element controls: the scale factors line and element deletion.
    let m = read(&deck(
        "*Section Controls, name=EC-1, hourglass=STIFFNESS\n0.5, 1., 1.\n",
    ));
    let p = m.elements[0].property.unwrap();
    assert_eq!(m.hourglass_scale(p), 0.5);
    let c = m.controls_of(p).unwrap();
    assert_eq!(c.hourglass, Some(HourglassControl::Stiffness));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);

    let m = read(&deck(
        "*Section Controls, name=EC-1, hourglass=ENHANCED, kinematic split=ORTHOGONAL, ELEMENT DELETION=YES\n1.5, 2., 1.\n",
    ));
    let p = m.elements[0].property.unwrap();
    assert_eq!(m.hourglass_scale(p), 1.5);
    assert_eq!(
        m.controls_of(p).unwrap().hourglass,
        Some(HourglassControl::Enhanced)
    );
    let w = warnings_at(&m, 26);
    assert_eq!(w.len(), 2, "{:?}", m.warnings);
    assert!(
        w[0].contains("hourglass=ENHANCED is read as railfe's stiffness"),
        "{}",
        w[0]
    );
    assert!(
        w[1].contains(
            "kinematic split=ORTHOGONAL, element deletion=YES, data field 2 = 2 not used"
        ),
        "{}",
        w[1]
    );
    // a section without controls keeps railfe's hourglass stiffness
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}"
    ));
    assert_eq!(m.hourglass_scale(0), 1.0);
    // the controls may follow the section, but must exist
    fails(&deck(""), 19, "undefined section controls 'EC-1'");
    fails(
        &deck("*Section Controls, name=EC-1\n0.\n"),
        27,
        "hourglass scale factor must be positive, read 0",
    );
}

#[test]
fn parameters_substitute_into_keyword_and_data_lines() {
    let deck = "\
*Heading
Bar <not a parameter>
*Parameter
# a beam of width w and height 2 w
w = 0.05
h = w*2
n = 2
L = 1.5e3 / 1000
mat = 'Steel'
rho = 7.8e3
*Node
1, 0., 0.
<n>, <L>, 0.
*Element, type=B21, elset=Beam
1, 1, <n>
*Beam Section, elset=Beam, material=<mat>, section=RECT
<w>, <h>
*Material, name=<mat>
*Density
<rho>
*Elastic
2.1e11, 0.3
";
    let m = read(deck);
    assert_eq!(m.heading, "Bar <not a parameter>");
    assert_eq!(m.nodes[1].label, 2);
    assert_eq!(m.nodes[1].x, [1.5, 0.0, 0.0]);
    assert!(matches!(
        &m.properties[0],
        Property::Beam { shape: BeamShape::Rect { a, b }, .. } if *a == 0.05 && *b == 0.1
    ));
    assert_eq!(m.materials[0].name, "Steel");
    assert_eq!(m.materials[0].density, Some(7800.0));
    fails(
        "*Parameter\nw = 2.5\n*Node\n1, <width>, 0.\n",
        4,
        "undefined parameter <width> (defined: w)",
    );
    fails("*Parameter\nw = 2.5\nh = w * (2\n", 3, "expected ')'");
    fails("*Parameter\nx = sqrt(-1)\n", 2, "math domain error");
}

#[test]
fn equations_read_with_node_sets_expanded() {
    // CalculiX's dashpot5 form: N, then node, dof, coefficient triplets.
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Nset, nset=Right\n3, 6\n*Nset, nset=Mid\n2, 5\n\
         *Equation\n2\n3, 1, 1., 2, 1, -1.\n\
         *Equation\n3\nRight, 2, 1., Mid, 2, -0.5\n1, 2, -0.5\n"
    ));
    let node = |label: u64| m.nodes.iter().position(|n| n.label == label).unwrap();
    let terms = |i: usize| -> Vec<(u64, u8, f64)> {
        m.equations[i]
            .terms
            .iter()
            .map(|t| (m.nodes[t.node].label, t.dof, t.coefficient))
            .collect()
    };
    assert_eq!(m.equations.len(), 3);
    assert_eq!(terms(0), vec![(3, 1, 1.0), (2, 1, -1.0)]);
    // the sets expand node by node in sorted order; the single node repeats
    assert_eq!(terms(1), vec![(3, 2, 1.0), (2, 2, -0.5), (1, 2, -0.5)]);
    assert_eq!(terms(2), vec![(6, 2, 1.0), (5, 2, -0.5), (1, 2, -0.5)]);
    assert_eq!(m.equations[0].origin.line, 30);
    assert_eq!(m.equations[0].terms[0].node, node(3));
    fails(
        &format!("{TWO_BRICKS}*Equation\n2\n3, 1, 0., 2, 1, -1.\n"),
        21,
        "the coefficient of the first term (the dof eliminated) must not be zero",
    );
    fails(
        &format!("{TWO_BRICKS}*Equation\n3\n3, 1, 1., 2, 1, -1.\n"),
        20,
        "the equation has 3 terms, only 2 given",
    );
    fails(
        &format!(
            "{TWO_BRICKS}*Equation\n2\n3, 1, 1., 2, 1, -1.\n*Equation\n2\n3, 1, 1., 4, 1, -1.\n"
        ),
        23,
        "node N3 dof 1 is already eliminated by the equation at forms.inp:20",
    );
    fails(
        &format!("{TWO_BRICKS}*Equation\n2\n3, 1, 1., 2, 7, -1.\n"),
        21,
        "field 5 (degree of freedom): expected 1 to 6, read '7'",
    );
}

#[test]
fn output_requests_railfe_cannot_honour_are_skipped_with_one_warning() {
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}{}",
        step(
            "*Output, field, number interval=200\n*Node Output\nA, RF, U, V, COORD\n\
             *Element Output, directions=YES\nDMICRT, EVF, LE, PE, PEEQ, S, SDV, STATUS\n\
             *Element Output, elset=Left\nSDV, TEMP\n\
             *Output, history\n*Energy Output\nALLKE, ALLHE\n*Energy Output\nDT\n\
             *Node File\nU\n*EL FILE, frequency=10\nS, E\n*Node Print, nset=Left\nU\n*El Print\nS\n*File Output, number interval=10\n"
        )
    ));
    let s = &m.steps[0];
    let f = &s.field_outputs[0];
    assert_eq!(f.node[0].variables, vec!["A", "RF", "U", "V"]);
    assert_eq!(f.element.len(), 1, "the all-skipped request adds nothing");
    assert_eq!(f.element[0].variables, vec!["LE", "PE", "PEEQ", "S"]);
    assert_eq!(s.history_outputs[0].energy, vec!["ALLKE"]);
    // one warning per keyword, each with its line
    let expect = [
        (29, "COORD not available in railfe, skipped"),
        (
            31,
            "DMICRT, EVF, SDV, STATUS not available in railfe, skipped",
        ),
        (
            31,
            "LE written as the small strain E (railfe's elements are small-strain: LE = E)",
        ),
        (33, "SDV, TEMP not available"),
        (36, "ALLHE not available"),
        (38, "DT not available"),
        (40, "*Node File: a .fil/.dat request, skipped"),
        (42, "*EL FILE: a .fil/.dat request, skipped"),
        (44, "*Node Print: a .fil/.dat request"),
        (46, "*El Print: a .fil/.dat request"),
        (48, "*File Output: a .fil/.dat request"),
    ];
    for (line, fragment) in expect {
        let w = warnings_at(&m, line);
        assert_eq!(w.len(), 1, "line {line}: {:?}", m.warnings);
        assert!(w[0].contains(fragment), "{} lacks {fragment}", w[0]);
    }
    assert_eq!(m.warnings.len(), 10, "{:?}", m.warnings);
}

#[test]
fn contact_output_variables_railfe_lacks_are_skipped() {
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}\
         *Surface, name=A\n1, S1\n*Surface, name=B\n2, S2\n*Surface Interaction, name=I\n{}",
        step(
            "*Contact Pair, interaction=I, mechanical constraint=PENALTY, cpset=P\nA, B\n\
             *Output, field\n*Contact Output\nCFORCE, CSTRESS\n\
             *Output, history\n*Contact Output, cpset=P\nCDISP, CFN\n"
        )
    ));
    let s = &m.steps[0];
    assert_eq!(s.field_outputs[0].contact[0].variables, vec!["CFORCE"]);
    assert_eq!(s.history_outputs[0].contact[0].variables, vec!["CFN"]);
    assert!(warnings_at(&m, 36)[0].contains("CSTRESS not available"));
    assert!(warnings_at(&m, 39)[0].contains("CDISP not available"));
}

#[test]
fn restart_read_is_refused_with_what_it_is() {
    fails(
        &format!("*Heading\nrestart\n*Restart, read, step=1\n{TWO_BRICKS}"),
        3,
        "*Restart, read: railfe continues a run with `railfe run DECK --restart`",
    );
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}{}",
        step("*Restart, write, number interval=2, time marks=YES\n")
    ));
    assert_eq!(
        m.steps[0].restart,
        railfe::model::RestartRequest::Intervals(2)
    );
    assert!(warnings_at(&m, 28)[0].contains("time marks is not used"));
}

#[test]
fn refused_keywords_say_why() {
    fails(
        &format!("{TWO_BRICKS}*Material, name=M\n*User Material, constants=2\n210000., 0.3\n"),
        20,
        "*User Material is not supported: user material subroutines (UMAT/VUMAT) cannot run in railfe",
    );
    // Mass scaling is read now (tests/mass_scaling.rs); outside a step it is refused as
    // the step data it is.
    fails(
        &format!("{TWO_BRICKS}*Fixed Mass Scaling, factor=10.\n"),
        19,
        "*Fixed Mass Scaling is step data: it must be inside a *Step",
    );
}

#[test]
fn calculix_zero_initial_displacements_and_contact_type() {
    let m = read(&format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}*Nset, nset=Nall, generate\n1, 12\n*Initial Conditions, type=DISPLACEMENT\nNall, 1, 0.\nNall, 2, 0.\n"
    ));
    assert!(warnings_at(&m, 27)[0].contains("type=DISPLACEMENT"));
    fails(
        &format!("{TWO_BRICKS}*Initial Conditions, type=DISPLACEMENT\n1, 1, 0.1\n"),
        20,
        "supported with zero values only",
    );
    fails(
        &format!(
            "{TWO_BRICKS}*Surface, name=A\n1, S1\n*Surface, name=B\n2, S2\n*Contact Pair, interaction=I, type=MASSLESS\nA, B\n"
        ),
        23,
        "type=MASSLESS is not supported (expected one of: NODE TO SURFACE, SURFACE TO SURFACE)",
    );
}

/// A deck file in a fresh directory.
fn deck_file(bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.inp");
    std::fs::write(&path, bytes).unwrap();
    (dir, path)
}

fn runnable() -> String {
    format!(
        "{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}{}",
        step("")
    )
}

#[test]
fn latin1_bytes_and_a_byte_order_mark() {
    // A Windows deck: BOM, CRLF, a Latin-1 e-acute (0xE9) in a comment and a degree sign
    // (0xB0) in a set name.
    let mut bytes = b"\xEF\xBB\xBF** Mod\xE8le de poutre\r\n".to_vec();
    bytes.extend_from_slice(runnable().replace('\n', "\r\n").as_bytes());
    bytes.extend_from_slice(b"*Nset, nset=Bord 90\xB0\r\n1\r\n");
    let (_dir, path) = deck_file(&bytes);
    let m = read_file(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        m.nsets.contains_key("BORD 90\u{B0}"),
        "{:?}",
        m.nsets.keys()
    );
    // the comment needs no word; the name does (its bytes were guessed)
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(
        m.warnings[0].contains(":30: bytes that are not UTF-8 read as Latin-1"),
        "{}",
        m.warnings[0]
    );
}

#[test]
fn empty_decks_and_decks_without_a_step_are_refused_with_a_line() {
    for (text, line) in [("", 1), ("** only a comment\n\n", 2)] {
        let (_dir, path) = deck_file(text.as_bytes());
        let e = read_file(&path).unwrap_err();
        assert_eq!(e.origin.line, line, "{e}");
        assert!(e.message.contains("the deck is empty"), "{e}");
        assert!(read_str(text, "x.inp").is_err());
    }
    // model data alone: read_str takes it (meshes, tests), a deck to run needs a step
    let model_only = format!("{TWO_BRICKS}*Solid Section, elset=Bricks, material=Steel\n{STEEL}");
    assert!(read_str(&model_only, "mesh.inp").is_ok());
    let (_dir, path) = deck_file(model_only.as_bytes());
    let e = read_file(&path).unwrap_err();
    assert!(e.message.contains("the deck has no *Step"), "{e}");
    assert_eq!(e.origin.line, 16, "{e}");
    let (_dir, path) = deck_file(runnable().as_bytes());
    assert!(read_file(&path).is_ok());
}

#[test]
fn long_tokens_are_cut_in_messages() {
    let token = "x".repeat(1 << 20);
    let e = read_str(&format!("*Node\n1, {token}, 0.\n"), "big.inp").unwrap_err();
    assert!(e.message.len() < 300, "{} bytes", e.message.len());
    assert!(
        e.message.contains(&format!("read '{}...'", "x".repeat(80))),
        "{e}"
    );
    let e = read_str(
        &format!("*Node\n1, 0., 0.\n*Nset, nset={token}\n7\n"),
        "big.inp",
    )
    .unwrap_err();
    assert!(e.message.len() < 300, "{} bytes", e.message.len());
}

#[test]
fn labels_beyond_what_railfe_stores_are_refused_and_generate_does_not_wrap() {
    fails(
        "*Node\n9223372036854775808, 0., 0.\n",
        2,
        "9223372036854775808 is above 9223372036854775807 (2^63 - 1), the largest label railfe stores",
    );
    fails(
        "*Node\n99999999999999999999999, 0., 0.\n",
        2,
        "is above 9223372036854775807",
    );
    // the largest label is fine
    let m = read("*Node\n9223372036854775807, 0., 0.\n");
    assert_eq!(m.nodes[0].label, i64::MAX as u64);
    // a generate range at the top of the label range ends (no wrap-around to 0)
    fails(
        "*Node\n9223372036854775807, 0., 0.\n*Nset, nset=Top, generate\n9223372036854775800, 9223372036854775807, 5\n",
        4,
        "set 'Top': undefined node 9223372036854775800",
    );
    let m = read("*Node\n9223372036854775807, 0., 0.\n*Nset, nset=Top, generate\n9223372036854775807, 9223372036854775807, 9223372036854775807\n");
    assert_eq!(m.nsets["TOP"].members, vec![0]);
}

#[test]
fn negative_rotary_inertia_is_refused() {
    let deck = |i: &str| {
        format!("*Node\n1, 0., 0., 0.\n*Element, type=ROTARYI, elset=R\n1, 1\n*Rotary Inertia, elset=R\n{i}\n")
    };
    fails(&deck("1., -2., 1."), 6, "I22 = -2 is negative");
    // I12 larger than the diagonal: no mass distribution has it
    fails(
        &deck("1., 1., 1., 2."),
        6,
        "I11 I22 - I12^2 = -3 is negative",
    );
    assert!(read_str(&deck("1., 2., 3., 0.5"), "ri.inp").is_ok());
}
