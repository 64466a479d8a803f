//! Writing assets to OBJ / PLY (see `write_asset`).
