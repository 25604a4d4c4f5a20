# placeholder until the plugin lands
add_custom_target(probe_oiio)
