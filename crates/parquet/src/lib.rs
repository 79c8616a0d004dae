//! Parquet files as csea writes and checks them: row groups encoded as pages ([`pages`]), the file
//! written with every page's CRC-32 ([`write`]), and the pages a reader reads checked against
//! theirs ([`check`]). Nothing here knows a results table's columns; that is `csea-results`'.

pub mod check;
pub mod footer;
pub mod pages;
pub mod write;

pub use check::{
    CheckError, Corrupt, Fault, Pages, check_chunk, check_file, check_file_sequential,
};
pub use footer::{Checked, FOOTER_SHA256, Footer, FooterFault, HEADERS_CRC32, check_footer};
pub use pages::{
    Chunk, ColumnChunks, Layout, Part, RowGroup, Serialized, back_to_back, read_pages,
};
pub use write::FileStream;
