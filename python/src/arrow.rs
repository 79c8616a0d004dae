//! Tables across the Arrow C stream interface, both ways, with no copy and no parquet round trip:
//! a data frame leaves as a PyCapsule named `arrow_array_stream` (the Arrow PyCapsule protocol,
//! which `polars.DataFrame(obj)` reads through `obj.__arrow_c_stream__()`), and a frame handed in
//! by Python (its `__arrow_c_stream__()`) arrives as a polars data frame.

use std::ffi::CStr;

use polars::prelude::{
    ArrayRef, CompatLevel, DataFrame, DataType, PlSmallStr, PolarsResult, SchemaExt, Series,
};
use polars_arrow::array::{Array, StructArray};
use polars_arrow::datatypes::{ArrowDataType, Field};
use polars_arrow::ffi::{ArrowArrayStream, ArrowArrayStreamReader, export_iterator};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyCapsule;

/// The capsule name the Arrow PyCapsule protocol gives a stream.
const STREAM: &CStr = c"arrow_array_stream";

/// A stream the capsule owns until a consumer moves it out (the C interface's `release`, which
/// the stream's `Drop` calls, is then null). Transparent: the capsule's pointer is the stream's.
#[repr(transparent)]
struct Owned(#[allow(dead_code)] ArrowArrayStream);
// SAFETY: the stream's private data (the batches and their schema) is owned, immutable data; the
// C stream interface lets a consumer on any thread take it.
unsafe impl Send for Owned {}

/// `frames` (of one schema) as a capsule holding one Arrow stream: one struct array per frame
/// chunk, the columns its fields.
pub fn export<'py>(py: Python<'py>, frames: Vec<DataFrame>) -> PyResult<Bound<'py, PyCapsule>> {
    let level = CompatLevel::newest();
    let schema = frames.first().map(|df| df.schema().to_arrow(level)).unwrap_or_default();
    let fields: Vec<Field> = schema.iter_values().cloned().collect();
    let dtype = ArrowDataType::Struct(fields);
    let mut batches: Vec<PolarsResult<Box<dyn Array>>> = Vec::new();
    for mut df in frames {
        df.rechunk_mut();
        for batch in df.iter_chunks(level, false) {
            let (rows, arrays) = (batch.height(), batch.into_arrays());
            batches.push(Ok(StructArray::new(dtype.clone(), rows, arrays, None).boxed()));
        }
    }
    let field = Field::new(PlSmallStr::EMPTY, dtype, false);
    let stream = export_iterator(Box::new(batches.into_iter()), field);
    PyCapsule::new_with_value(py, Owned(stream), STREAM)
}

/// The frame whose `__arrow_c_stream__()` capsule is `capsule`.
pub fn import(capsule: &Bound<'_, PyAny>) -> PyResult<DataFrame> {
    let capsule = capsule
        .cast::<PyCapsule>()
        .map_err(|_| PyTypeError::new_err("expected an Arrow stream PyCapsule"))?;
    let pointer = capsule.pointer_checked(Some(STREAM))?;
    // SAFETY: a capsule named `arrow_array_stream` holds an `ArrowArrayStream` (the protocol); it
    // is moved out and an empty (released) stream left behind, as consumers must.
    let stream = unsafe {
        std::ptr::replace(pointer.as_ptr().cast::<ArrowArrayStream>(), ArrowArrayStream::empty())
    };
    let bad = |e: polars::prelude::PolarsError| PyValueError::new_err(format!("the frame: {e}"));
    // SAFETY: the stream was just taken from a live capsule and is read only here.
    let mut reader = unsafe { ArrowArrayStreamReader::try_new(Box::new(stream)) }.map_err(bad)?;
    let ArrowDataType::Struct(fields) = reader.field().dtype.clone() else {
        return Err(PyValueError::new_err("the frame's Arrow stream is not of struct arrays"));
    };
    let mut chunks: Vec<Vec<ArrayRef>> = vec![Vec::new(); fields.len()];
    let mut rows = 0;
    // SAFETY: as above.
    while let Some(batch) = unsafe { reader.next() } {
        let batch = batch.map_err(bad)?;
        let s = batch
            .as_any()
            .downcast_ref::<StructArray>()
            .ok_or_else(|| PyValueError::new_err("the frame's Arrow stream is not of structs"))?;
        rows += s.len();
        for (c, a) in chunks.iter_mut().zip(s.values()) {
            c.push(a.clone());
        }
    }
    let columns = fields
        .iter()
        .zip(chunks)
        .map(|(f, c)| {
            let s = match c.is_empty() {
                true => Series::new_empty(f.name.clone(), &DataType::from_arrow_field(f)),
                false => Series::try_from((f.name.clone(), c)).map_err(bad)?,
            };
            Ok(s.into())
        })
        .collect::<PyResult<Vec<_>>>()?;
    DataFrame::new(rows, columns).map_err(bad)
}
