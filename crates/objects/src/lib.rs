//! The built-in procedural OpenDexVerse object pool (categories, instances, parts, size classes, splits) and mesh importers.
