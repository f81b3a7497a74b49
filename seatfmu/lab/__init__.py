"""Laboratory tests and their metrics: floor excitations, the sine sweep, the
random test and the ISO 2631-1 assessment."""
