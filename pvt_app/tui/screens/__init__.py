"""One screen per region of the work: site, world, plan, edit, rehearse; and help."""
