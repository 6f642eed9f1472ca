//! VTK output: one XML UnstructuredGrid file (`<job>_<NNNNN>.vtu`) per output frame and a
//! `<job>.pvd` collection listing every frame with its time, so ParaView opens the whole
//! run as one animation.
//!
//! # What a frame holds
//! - Points: the *reference* coordinates. Displacements are the point array `U`; the user
//!   applies ParaView's "Warp By Vector" (U is tagged as the active vectors, so it is the
//!   default choice).
//! - Cells: [`CellKind`] hexahedra (C3D8R, C3D8), quads (CPS4R, R3D4), lines (beams, springs,
//!   dashpots, R2D2) and vertices (MASS, ROTARYI); the beams' solids (`beam_profiles`) are
//!   hexahedra and wedges.
//! - Point arrays passed by the solver: `U`, `V`, `A`, `RF` (3 components each) and any other
//!   [`Field`]; `NODE_ID` (the deck's node labels, Int64, the type of VTK's `vtkIdType`) is
//!   written by this module from [`Mesh::node_ids`].
//! - Cell arrays passed by the solver: `S` (6 components), `MISES`, and any other (`PEEQ`,
//!   the strains `E`, `LE`, `PE` with engineering shears as ABAQUS writes them, `CFORCE`, ...); `ELEMENT_ID` (Int64) is written from [`Mesh::element_ids`].
//! - **Six-component arrays are symmetric tensors.** The solver passes them in ABAQUS order
//!   11, 22, 33, 12, 13, 23; they are written in the order ParaView names XX, YY, ZZ, XY, YZ, XZ,
//!   i.e. the last two components are swapped. This applies to every 6-component array
//!   (`S`, `E`, `LE`, `PE`), point or cell.
//! - All values are Float64; connectivity and offsets UInt64 (read by VTK 9.1 and ParaView 5.11).
//!
//! # Encoding
//! vtkio 0.7.0-rc2 writes inline base64 data compressed with ZLib (flate2), with a UInt64
//! header (XML file version 1.0). vtkio has no .pvd support: the collection file is written
//! here by hand. Both files are written atomically (`<file>.tmp`, then rename).

use super::parts::CellGroups;
use super::{other_error, write_atomically};
use crate::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};
use vtkio::xml::Compressor;

/// ZLib level 1 (fastest): float fields compress little better at higher levels, and at
/// level 6 compression took most of a short run's wall time.
const COMPRESSION_LEVEL: u32 = 1;

/// The VTK cell shapes railfe writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellKind {
    /// VTK_HEXAHEDRON (12), 8 nodes in ABAQUS C3D8 order (which is VTK's order).
    Hexahedron,
    /// VTK_QUAD (9), 4 nodes.
    Quad,
    /// VTK_WEDGE (13), 6 nodes: triangle 0, 1, 2 (its right-hand normal pointing away from
    /// the other) and triangle 3, 4, 5 (the rendered circular beam sections).
    Wedge,
    /// VTK_LINE (3), 2 nodes.
    Line,
    /// VTK_VERTEX (1), 1 node.
    Vertex,
}

impl CellKind {
    pub fn node_count(self) -> usize {
        match self {
            CellKind::Hexahedron => 8,
            CellKind::Quad => 4,
            CellKind::Wedge => 6,
            CellKind::Line => 2,
            CellKind::Vertex => 1,
        }
    }

    fn vtk_type(self) -> CellType {
        match self {
            CellKind::Hexahedron => CellType::Hexahedron,
            CellKind::Quad => CellType::Quad,
            CellKind::Wedge => CellType::Wedge,
            CellKind::Line => CellType::Line,
            CellKind::Vertex => CellType::Vertex,
        }
    }
}

/// The mesh every frame of a series is drawn on.
///
/// Cells are stored flat, VTK-style, to avoid one allocation per element on large models:
/// cell `c` has kind `cell_kinds[c]` and the point indices
/// `connectivity[offsets[c] - n .. offsets[c]]`, where `offsets[c]` is the *end* of the cell
/// in `connectivity` and `n` its node count. Build it with [`Mesh::new`] and
/// [`Mesh::push_cell`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Reference coordinates.
    pub points: Vec<[f64; 3]>,
    /// The deck's label of each point (written as `NODE_ID`).
    pub node_ids: Vec<u64>,
    pub cell_kinds: Vec<CellKind>,
    /// Point indices (0-based into `points`) of all cells, concatenated.
    pub connectivity: Vec<usize>,
    /// End of each cell in `connectivity`.
    pub offsets: Vec<usize>,
    /// The deck's label of each cell (written as `ELEMENT_ID`).
    pub element_ids: Vec<u64>,
    /// Part and set of each cell (written as `PART`, `SET_<name>` and the field data's
    /// `PART_NAMES`); empty: not written.
    pub groups: CellGroups,
}

impl Mesh {
    pub fn new(points: Vec<[f64; 3]>, node_ids: Vec<u64>) -> Self {
        Mesh {
            points,
            node_ids,
            ..Mesh::default()
        }
    }

    /// Append a cell with the given point indices and element label.
    pub fn push_cell(&mut self, kind: CellKind, point_indices: &[usize], element_id: u64) {
        self.cell_kinds.push(kind);
        self.connectivity.extend_from_slice(point_indices);
        self.offsets.push(self.connectivity.len());
        self.element_ids.push(element_id);
    }

    /// The VTK mesh of a model: every element as a cell (beams, connectors and R2D2 as
    /// lines, point elements as vertices, R3D4 as quads), on the model's coordinates.
    pub fn of(mesh: &crate::engine::Mesh) -> Mesh {
        use crate::engine::block::CellShape;
        let mut m = Mesh::new(mesh.coordinates.clone(), mesh.node_label.clone());
        let mut nodes = Vec::new();
        for e in 0..mesh.element_count() {
            let kind = match CellShape::of(mesh.element_type[e]) {
                CellShape::Hexahedron => CellKind::Hexahedron,
                CellShape::Quad => CellKind::Quad,
                CellShape::Line => CellKind::Line,
                CellShape::Vertex => CellKind::Vertex,
            };
            nodes.clear();
            nodes.extend(mesh.element_nodes(e).iter().map(|&n| n as usize));
            m.push_cell(kind, &nodes, mesh.element_label[e]);
        }
        m
    }

    pub fn point_count(&self) -> usize {
        self.points.len()
    }

    pub fn cell_count(&self) -> usize {
        self.cell_kinds.len()
    }

    /// Check the mesh is self-consistent, so that a bad mesh is reported instead of
    /// producing a file ParaView cannot open.
    fn validate(&self) -> Result<(), String> {
        let (n_points, n_cells) = (self.points.len(), self.cell_kinds.len());
        if self.node_ids.len() != n_points {
            return Err(format!(
                "{} node ids for {n_points} points",
                self.node_ids.len()
            ));
        }
        if self.offsets.len() != n_cells || self.element_ids.len() != n_cells {
            return Err(format!(
                "{n_cells} cells but {} offsets and {} element ids",
                self.offsets.len(),
                self.element_ids.len()
            ));
        }
        // vtkio stores the point and cell counts as u32.
        if u32::try_from(n_points).is_err() || u32::try_from(n_cells).is_err() {
            return Err(format!(
                "{n_points} points and {n_cells} cells exceed the VTK XML writer's limit"
            ));
        }
        let mut start = 0;
        for (c, (&kind, &end)) in self.cell_kinds.iter().zip(&self.offsets).enumerate() {
            if end < start || end - start != kind.node_count() || end > self.connectivity.len() {
                return Err(format!(
                    "cell {c} ({kind:?}, element {}) does not have {} nodes",
                    self.element_ids[c],
                    kind.node_count()
                ));
            }
            if let Some(&p) = self.connectivity[start..end]
                .iter()
                .find(|&&p| p >= n_points)
            {
                return Err(format!(
                    "cell {c} (element {}) refers to point {p} of {n_points}",
                    self.element_ids[c]
                ));
            }
            start = end;
        }
        if start != self.connectivity.len() {
            return Err("connectivity longer than its cells".to_string());
        }
        let g = &self.groups;
        if !g.is_empty() {
            if g.part.len() != n_cells || g.sets.iter().any(|(_, f)| f.len() != n_cells) {
                return Err(format!(
                    "part or set flags not given for all {n_cells} cells"
                ));
            }
            if let Some(&p) = g.part.iter().find(|&&p| p as usize >= g.part_names.len()) {
                return Err(format!("part id {p} has no name"));
            }
        }
        for (what, ids) in [("node", &self.node_ids), ("element", &self.element_ids)] {
            if let Some(id) = ids.iter().find(|&&id| i64::try_from(id).is_err()) {
                return Err(format!("{what} id {id} does not fit in Int64"));
            }
        }
        Ok(())
    }
}

/// One named array of a frame: `data` holds `components` values per point (or cell),
/// point after point.
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    pub name: &'a str,
    pub components: usize,
    pub data: &'a [f64],
}

/// ABAQUS order 11, 22, 33, 12, 13, 23 to ParaView's XX, YY, ZZ, XY, YZ, XZ.
pub fn abaqus_to_paraview_tensor(t: [f64; 6]) -> [f64; 6] {
    [t[0], t[1], t[2], t[3], t[5], t[4]]
}

/// The frames of one job: the mesh, in the form vtkio takes, and the frames written so far.
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    job: String,
    n_points: usize,
    n_cells: usize,
    points: Vec<f64>,
    connectivity: Vec<u64>,
    offsets: Vec<u64>,
    types: Vec<CellType>,
    node_ids: Vec<i64>,
    element_ids: Vec<i64>,
    /// `PART` (empty when the mesh has no groups) and the `SET_<name>` flags.
    part: Vec<i32>,
    /// The point array `PART` (instances' nodes; empty without instances).
    point_part: Vec<i32>,
    sets: Vec<(String, Vec<u8>)>,
    /// The `<FieldData>` element every frame carries (empty without groups).
    field_data: String,
    /// The part id table for the `.pvd`'s comment ("0 = RAILS, ...").
    part_table: String,
    /// (time, file name relative to `dir`) of every frame written.
    frames: Vec<(f64, String)>,
    /// Frames the `.pvd` on disk lists, and when it was last written: it is rewritten at most
    /// once per [`PVD_INTERVAL`] and on [`VtkSeries::flush`], so frame output stays linear in
    /// the number of frames; it only ever lists frames already on disk.
    pvd_frames: usize,
    pvd_written: Option<std::time::Instant>,
}

/// The shortest wall time between two rewrites of the `.pvd` during a run.
const PVD_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

impl VtkSeries {
    /// Start a series of frames `<dir>/<job>_NNNNN.vtu`; creates `dir` if needed.
    pub fn new(dir: &Path, job: &str, mesh: Mesh) -> Result<Self, Error> {
        let invalid =
            |message: String| Error::io(format!("VTK output of job {job:?}"), other_error(message));
        if job.is_empty() || job.contains(['/', '\\']) {
            return Err(invalid(
                "the job name must be a plain file name".to_string(),
            ));
        }
        mesh.validate().map_err(invalid)?;
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::io(format!("creating output directory {}", dir.display()), e))?;
        let ids = |v: &[u64]| v.iter().map(|&id| id as i64).collect(); // range checked by validate
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            job: job.to_string(),
            n_points: mesh.points.len(),
            n_cells: mesh.cell_kinds.len(),
            points: mesh.points.iter().flatten().copied().collect(),
            connectivity: mesh.connectivity.iter().map(|&p| p as u64).collect(),
            offsets: mesh.offsets.iter().map(|&o| o as u64).collect(),
            types: mesh.cell_kinds.iter().map(|k| k.vtk_type()).collect(),
            node_ids: ids(&mesh.node_ids),
            element_ids: ids(&mesh.element_ids),
            part: mesh.groups.part.iter().map(|&p| p as i32).collect(),
            point_part: if mesh.groups.point_part.len() == mesh.points.len() {
                mesh.groups.point_part.clone()
            } else {
                Vec::new()
            },
            sets: mesh
                .groups
                .sets
                .iter()
                .map(|(n, f)| (format!("SET_{n}"), f.clone()))
                .collect(),
            field_data: field_data(&mesh.groups.part_names),
            part_table: mesh.groups.part_table(),
            frames: Vec::new(),
            pvd_frames: 0,
            pvd_written: None,
        })
    }

    /// Continue a series whose first frames are `frames` (a restart point's listing): the
    /// next frame takes the next number; the `.pvd` is rewritten to list exactly these.
    pub fn resume(&mut self, frames: Vec<(f64, String)>) -> Result<(), Error> {
        self.frames = frames;
        self.write_pvd()
    }

    /// The frames written so far: (time, file name relative to the output directory).
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// Rewrite `<job>.pvd` (atomically) if it does not list every frame yet.
    pub fn flush(&mut self) -> Result<(), Error> {
        if self.pvd_frames != self.frames.len() || self.pvd_written.is_none() {
            self.write_pvd()?;
        }
        Ok(())
    }

    fn write_pvd(&mut self) -> Result<(), Error> {
        write_atomically(&self.pvd_path(), |w| {
            w.write_all(pvd_collection(&self.frames, &self.part_table).as_bytes())
        })?;
        self.pvd_frames = self.frames.len();
        self.pvd_written = Some(std::time::Instant::now());
        Ok(())
    }

    /// Write `<job>_<NNNNN>.vtu` for the state at `time`; the `.pvd` follows at most once a
    /// second and on [`VtkSeries::flush`]. Returns the path of the frame.
    pub fn write_frame(
        &mut self,
        time: f64,
        point_fields: &[Field],
        cell_fields: &[Field],
    ) -> Result<PathBuf, Error> {
        let name = format!("{}_{:05}.vtu", self.job, self.frames.len());
        let path = self.write_vtu(&name, time, point_fields, cell_fields)?;
        self.frames.push((time, name));
        if self.pvd_written.is_none_or(|t| t.elapsed() >= PVD_INTERVAL) {
            self.write_pvd()?;
        }
        Ok(path)
    }

    /// Write the frame `<dir>/<file>` (a name of its own, not a number: a peak frame) for
    /// the state at `time`, and list it in the `.pvd` at once; a file already listed is
    /// replaced, with its new time.
    pub fn write_named_frame(
        &mut self,
        file: &str,
        time: f64,
        point_fields: &[Field],
        cell_fields: &[Field],
    ) -> Result<PathBuf, Error> {
        let path = self.write_vtu(file, time, point_fields, cell_fields)?;
        match self.frames.iter_mut().find(|(_, f)| f == file) {
            Some(entry) => entry.0 = time,
            None => self.frames.push((time, file.to_string())),
        }
        self.write_pvd()?;
        Ok(path)
    }

    fn write_vtu(
        &self,
        name: &str,
        time: f64,
        point_fields: &[Field],
        cell_fields: &[Field],
    ) -> Result<PathBuf, Error> {
        let path = self.dir.join(name);
        let context = || format!("writing {}", path.display());
        if !time.is_finite() {
            return Err(Error::io(
                context(),
                other_error(format!("frame time {time}")),
            ));
        }
        let mut data = Attributes {
            point: attributes(point_fields, self.n_points, "NODE_ID", &self.node_ids)
                .map_err(|m| Error::io(context(), other_error(m)))?,
            cell: attributes(cell_fields, self.n_cells, "ELEMENT_ID", &self.element_ids)
                .map_err(|m| Error::io(context(), other_error(m)))?,
        };
        if let Some(f) = cell_fields
            .iter()
            .find(|f| f.name == "PART" || f.name.starts_with("SET_"))
        {
            let message = format!("array {} is reserved for the part and set flags", f.name);
            return Err(Error::io(context(), other_error(message)));
        }
        if let Some(f) = point_fields.iter().find(|f| f.name == "PART") {
            let message = format!(
                "point array {} is reserved for the instance of each node",
                f.name
            );
            return Err(Error::io(context(), other_error(message)));
        }
        if !self.point_part.is_empty() {
            data.point.push(Attribute::DataArray(DataArray {
                name: "PART".to_string(),
                elem: ElementType::Generic(1),
                data: self.point_part.clone().into(),
            }));
        }
        if !self.part.is_empty() {
            data.cell.push(Attribute::DataArray(DataArray {
                name: "PART".to_string(),
                elem: ElementType::Generic(1),
                data: self.part.clone().into(),
            }));
        }
        for (name, flags) in &self.sets {
            data.cell.push(Attribute::DataArray(DataArray {
                name: name.clone(),
                elem: ElementType::Generic(1),
                data: flags.clone().into(),
            }));
        }
        let vtk = Vtk {
            version: Version::new_xml(1, 0),
            title: String::new(),
            byte_order: ByteOrder::LittleEndian,
            file_path: None,
            data: DataSet::inline(UnstructuredGridPiece {
                points: self.points.clone().into(),
                cells: Cells {
                    cell_verts: VertexNumbers::XML {
                        connectivity: self.connectivity.clone(),
                        offsets: self.offsets.clone(),
                    },
                    types: self.types.clone(),
                },
                data,
            }),
        };
        let file = vtk
            .try_into_xml_format(Compressor::ZLib, COMPRESSION_LEVEL)
            .map_err(|e| Error::io(context(), other_error(e)))?;
        if self.field_data.is_empty() {
            write_atomically(&path, |w| file.write(w).map_err(other_error))?;
        } else {
            // vtkio writes no dataset-level field data: insert it where VTK's own writer
            // puts it, first in the <UnstructuredGrid> element.
            let mut text = Vec::new();
            file.write(&mut text)
                .map_err(|e| Error::io(context(), other_error(e)))?;
            let tag = b"<UnstructuredGrid>";
            let at = text
                .windows(tag.len())
                .position(|w| w == tag)
                .ok_or_else(|| {
                    Error::io(context(), other_error("no <UnstructuredGrid> element"))
                })?
                + tag.len();
            write_atomically(&path, |w| {
                w.write_all(&text[..at])?;
                w.write_all(self.field_data.as_bytes())?;
                w.write_all(&text[at..])
            })?;
        }
        Ok(path)
    }

    /// `<dir>/<job>.pvd`, the file to open in ParaView.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.job))
    }

    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }
}

/// The vtkio attributes of one frame: the fields (6-component ones reordered) followed by the
/// id array. Errors name the field that does not fit.
fn attributes(
    fields: &[Field],
    count: usize,
    id_name: &str,
    ids: &[i64],
) -> Result<Vec<Attribute>, String> {
    let mut out = Vec::with_capacity(fields.len() + 1);
    for (i, field) in fields.iter().enumerate() {
        if field.name.is_empty() || field.components == 0 {
            return Err(format!("field {i} has no name or no components"));
        }
        if field.name == id_name || fields[..i].iter().any(|f| f.name == field.name) {
            return Err(format!("array {} given twice", field.name));
        }
        if field.data.len() != count * field.components {
            return Err(format!(
                "array {} has {} values, expected {count} x {}",
                field.name,
                field.data.len(),
                field.components
            ));
        }
        let data: Vec<f64> = if field.components == 6 {
            field
                .data
                .chunks_exact(6)
                .flat_map(|t| abaqus_to_paraview_tensor([t[0], t[1], t[2], t[3], t[4], t[5]]))
                .collect()
        } else {
            field.data.to_vec()
        };
        // U is the active vector array, so that ParaView's Warp By Vector picks it.
        let elem = if field.name == "U" && field.components == 3 {
            ElementType::Vectors
        } else {
            ElementType::Generic(field.components as u32)
        };
        out.push(Attribute::DataArray(DataArray {
            name: field.name.to_string(),
            elem,
            data: data.into(),
        }));
    }
    out.push(Attribute::DataArray(DataArray {
        name: id_name.to_string(),
        elem: ElementType::Generic(1),
        data: ids.to_vec().into(),
    }));
    Ok(out)
}

/// The `<FieldData>` element naming the parts: a VTK string array `PART_NAMES` whose
/// tuple `k` is the name of part `k` (ASCII format, as VTK's writer writes string arrays:
/// the bytes as decimal numbers, each string ended by a 0). Empty without parts.
fn field_data(part_names: &[String]) -> String {
    if part_names.is_empty() {
        return String::new();
    }
    let mut bytes = String::new();
    for name in part_names {
        for b in name.bytes().filter(|&b| b != 0) {
            bytes.push_str(&format!("{b} "));
        }
        bytes.push_str("0 ");
    }
    format!(
        "\n<FieldData>\n<Array type=\"String\" Name=\"PART_NAMES\" NumberOfTuples=\"{}\" format=\"ascii\">\n{}\n</Array>\n</FieldData>\n",
        part_names.len(),
        bytes.trim_end()
    )
}

/// The .pvd collection XML for the given (time, relative file name) frames, with the part
/// id table (`part_table`, may be empty) as a comment. Times are printed in Rust's
/// shortest round-trip form (`{:e}`), so they read back exactly.
fn pvd_collection(frames: &[(f64, String)], part_table: &str) -> String {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n",
    );
    if !part_table.is_empty() {
        // "--" may not appear inside an XML comment.
        xml.push_str(&format!(
            "  <!-- cell array PART: {} -->\n",
            part_table.replace("--", "- -")
        ));
    }
    xml.push_str("  <Collection>\n");
    for (time, file) in frames {
        xml.push_str(&format!(
            "    <DataSet timestep=\"{time:e}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            xml_escape(file)
        ));
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    xml
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_hex() -> Mesh {
        let points: Vec<[f64; 3]> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let mut mesh = Mesh::new(points, (1..=8).collect());
        mesh.push_cell(CellKind::Hexahedron, &[0, 1, 3, 2, 4, 5, 7, 6], 101);
        mesh
    }

    #[test]
    fn tensor_swaps_13_and_23() {
        // ABAQUS 11,22,33,12,13,23 -> ParaView XX,YY,ZZ,XY,YZ,XZ: YZ is 23, XZ is 13.
        let s = abaqus_to_paraview_tensor([11.0, 22.0, 33.0, 12.0, 13.0, 23.0]);
        assert_eq!(s, [11.0, 22.0, 33.0, 12.0, 23.0, 13.0]);
    }

    #[test]
    fn six_component_fields_are_written_in_paraview_order() {
        let s = [11.0, 22.0, 33.0, 12.0, 13.0, 23.0];
        let attrs = attributes(
            &[Field {
                name: "S",
                components: 6,
                data: &s,
            }],
            1,
            "ELEMENT_ID",
            &[7],
        )
        .unwrap();
        let Attribute::DataArray(array) = &attrs[0] else {
            panic!("S is a data array")
        };
        assert_eq!(array.name, "S");
        assert_eq!(
            array.data.clone().into_vec::<f64>().unwrap(),
            vec![11.0, 22.0, 33.0, 12.0, 23.0, 13.0]
        );
        assert_eq!(attrs[1].name(), "ELEMENT_ID");
    }

    #[test]
    fn pvd_lists_frames_with_times() {
        let dir = tempfile::tempdir().unwrap();
        let mut series = VtkSeries::new(&dir.path().join("vtk"), "job", one_hex()).unwrap();
        let u = vec![0.0; 24];
        let fields = [Field {
            name: "U",
            components: 3,
            data: &u,
        }];
        for time in [0.0, 1.25e-3, 0.1] {
            series.write_frame(time, &fields, &[]).unwrap();
        }
        assert_eq!(series.frame_count(), 3);
        // Between flushes the .pvd lists a prefix of the frames (here the first: the later
        // ones came within a second of it), every one of them on disk.
        let early = std::fs::read_to_string(series.pvd_path()).unwrap();
        assert!(early.contains("job_00000.vtu"), "{early}");
        for (_, name) in &series.frames()[..early.matches("<DataSet").count()] {
            assert!(dir.path().join("vtk").join(name).exists());
        }
        series.flush().unwrap();
        let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
        assert!(pvd.starts_with("<?xml version=\"1.0\"?>"), "{pvd}");
        assert!(
            pvd.contains("<VTKFile type=\"Collection\" version=\"0.1\""),
            "{pvd}"
        );
        for (time, n) in [("0e0", 0), ("1.25e-3", 1), ("1e-1", 2)] {
            let entry = format!(
                "<DataSet timestep=\"{time}\" group=\"\" part=\"0\" file=\"job_{n:05}.vtu\"/>"
            );
            assert!(pvd.contains(&entry), "missing {entry} in\n{pvd}");
        }
        // 0.1 must come back exactly from the text.
        assert!(pvd.contains(&format!("timestep=\"{:e}\"", 0.1_f64)));
        let names: Vec<_> = std::fs::read_dir(dir.path().join("vtk"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
        assert_eq!(names.len(), 4, "{names:?}");
    }

    #[test]
    fn frame_is_compressed_xml_and_reads_back_through_vtkio() {
        let dir = tempfile::tempdir().unwrap();
        let mut series = VtkSeries::new(dir.path(), "j", one_hex()).unwrap();
        let u: Vec<f64> = (0..24).map(|i| i as f64 * 0.5).collect();
        let path = series
            .write_frame(
                0.5,
                &[Field {
                    name: "U",
                    components: 3,
                    data: &u,
                }],
                &[],
            )
            .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("compressor=\"vtkZLibDataCompressor\""),
            "{text}"
        );
        let vtk = Vtk::import(&path).unwrap();
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
            panic!("unstructured grid expected")
        };
        let piece = pieces[0].load_piece_data(None).unwrap();
        assert_eq!(piece.num_points(), 8);
        let Attribute::DataArray(back) = &piece.data.point[0] else {
            panic!("U is a data array")
        };
        assert_eq!(back.data.clone().into_vec::<f64>().unwrap(), u);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let mut mesh = one_hex();
        mesh.connectivity[3] = 99;
        let dir = tempfile::tempdir().unwrap();
        let err = VtkSeries::new(dir.path(), "j", mesh).unwrap_err();
        assert!(err.to_string().contains("refers to point 99"), "{err}");

        let mut series = VtkSeries::new(dir.path(), "j", one_hex()).unwrap();
        let short = [0.0; 5];
        let err = series
            .write_frame(
                0.0,
                &[Field {
                    name: "V",
                    components: 3,
                    data: &short,
                }],
                &[],
            )
            .unwrap_err();
        assert!(err.to_string().contains("array V has 5 values"), "{err}");
        let err = series.write_frame(f64::NAN, &[], &[]).unwrap_err();
        assert!(err.to_string().contains("frame time NaN"), "{err}");
        assert_eq!(series.frame_count(), 0);
    }
}
