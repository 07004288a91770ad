"""The parts of tools/make_doc_images.py: image files (files), text and tone mapping (drawing),
the test pattern and the layouts' formulas (pattern), the layout pictures (layouts) and the
renders (renders)."""
