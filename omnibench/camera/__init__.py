"""Camera geometry: lens models, dual-fisheye <-> ERP maps, ground distance, the periodic seam (spec §4)."""
