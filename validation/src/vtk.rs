//! ParaView's XML VTK formats: image data (`.vti`) for the fluid fields, poly data (`.vtp`) for
//! the discs as points, and a collection (`.pvd`) that makes a time series of them. Binary
//! output is raw appended data: each array is a `UInt64` byte count followed by its values in
//! little-endian order, after the `_` that opens `<AppendedData encoding="raw">`, and each
//! `DataArray` names its block by `offset` (bytes from that `_`). ASCII is the readable option.
//! SI units; fluid points sit at the node centres.

use std::fmt::Write;

/// How the arrays are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Raw appended binary (compact, exact; what ParaView reads fastest).
    Binary,
    /// Text inside each `DataArray` (nine significant digits).
    Ascii,
}

/// The values of one array.
#[derive(Clone, Copy, Debug)]
pub enum Values<'a> {
    F64(&'a [f64]),
    I64(&'a [i64]),
}

impl Values<'_> {
    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I64(_) => "Int64",
        }
    }
    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I64(v) => v.len(),
        }
    }
    fn bytes(&self, out: &mut Vec<u8>) {
        match self {
            Values::F64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::I64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        }
    }
    fn text(&self) -> String {
        match self {
            Values::F64(v) => v.iter().map(|x| format!("{x:.9e}")).collect::<Vec<_>>().join(" "),
            Values::I64(v) => v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" "),
        }
    }
}

/// A named array of `components` values per point (flat, point after point).
#[derive(Clone, Copy, Debug)]
pub struct Array<'a> {
    pub name: &'a str,
    pub components: usize,
    pub values: Values<'a>,
}

/// Collects the `DataArray` elements of a document and, for binary, their appended blocks.
struct Arrays {
    encoding: Encoding,
    appended: Vec<u8>,
}

impl Arrays {
    fn write(&mut self, s: &mut String, indent: &str, a: &Array) {
        let _ = write!(
            s,
            "{indent}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"",
            a.values.type_name(),
            a.name,
            a.components
        );
        match self.encoding {
            Encoding::Ascii => {
                let _ = writeln!(s, " format=\"ascii\">\n{indent}  {}\n{indent}</DataArray>", a.values.text());
            }
            Encoding::Binary => {
                let _ = writeln!(s, " format=\"appended\" offset=\"{}\"/>", self.appended.len());
                let bytes = (a.values.len() * 8) as u64;
                self.appended.extend_from_slice(&bytes.to_le_bytes());
                a.values.bytes(&mut self.appended);
            }
        }
    }

    /// Closes the document: the appended block (binary) and the root element.
    fn finish(self, mut s: String) -> Vec<u8> {
        let mut out = Vec::new();
        if self.encoding == Encoding::Binary {
            s.push_str("  <AppendedData encoding=\"raw\">\n   _");
            out.extend_from_slice(s.as_bytes());
            out.extend_from_slice(&self.appended);
            out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
        } else {
            s.push_str("</VTKFile>\n");
            out.extend_from_slice(s.as_bytes());
        }
        out
    }
}

fn header(kind: &str, encoding: Encoding) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n");
    let _ = write!(s, "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\"");
    if encoding == Encoding::Binary {
        s.push_str(" header_type=\"UInt64\"");
    }
    s.push_str(">\n");
    s
}

/// An `.vti` document for an `nx × ny` grid with spacing `dx` (m) and point arrays indexed
/// `y * nx + x` (times components).
pub fn image_data(nx: usize, ny: usize, dx: f64, arrays: &[Array], encoding: Encoding) -> Vec<u8> {
    let mut s = header("ImageData", encoding);
    let extent = format!("0 {} 0 {} 0 0", nx.saturating_sub(1), ny.saturating_sub(1));
    let h = 0.5 * dx;
    let _ = writeln!(s, "  <ImageData WholeExtent=\"{extent}\" Origin=\"{h} {h} 0\" Spacing=\"{dx} {dx} {dx}\">");
    let _ = writeln!(s, "    <Piece Extent=\"{extent}\">");
    let _ = writeln!(s, "      <PointData>");
    let mut w = Arrays { encoding, appended: Vec::new() };
    for a in arrays {
        w.write(&mut s, "        ", a);
    }
    s.push_str("      </PointData>\n    </Piece>\n  </ImageData>\n");
    w.finish(s)
}

/// An `.vtp` document of `points` (m, in the z = 0 plane), one vertex each, with point arrays.
pub fn points(points: &[[f64; 2]], arrays: &[Array], encoding: Encoding) -> Vec<u8> {
    let n = points.len();
    let mut s = header("PolyData", encoding);
    let _ = writeln!(s, "  <PolyData>");
    let _ = writeln!(s, "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
    let mut w = Arrays { encoding, appended: Vec::new() };
    s.push_str("      <PointData>\n");
    for a in arrays {
        w.write(&mut s, "        ", a);
    }
    s.push_str("      </PointData>\n      <Points>\n");
    let xyz: Vec<f64> = points.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
    w.write(&mut s, "        ", &Array { name: "Points", components: 3, values: Values::F64(&xyz) });
    s.push_str("      </Points>\n      <Verts>\n");
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    w.write(&mut s, "        ", &Array { name: "connectivity", components: 1, values: Values::I64(&connectivity) });
    w.write(&mut s, "        ", &Array { name: "offsets", components: 1, values: Values::I64(&offsets) });
    s.push_str("      </Verts>\n    </Piece>\n  </PolyData>\n");
    w.finish(s)
}

/// A `.pvd` collection: one data set per (time in s, file relative to the `.pvd`).
pub fn collection(entries: &[(f64, String)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (t, file) in entries {
        let _ = writeln!(s, "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>");
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}
