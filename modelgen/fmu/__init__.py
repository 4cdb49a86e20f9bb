"""FMU generation: components (plant, controllers, …) rendered from templates/fmu.

:mod:`.component` describes an FMU (variables, C model source); :mod:`.build`
renders the generic FMI layer, compiles and packs it reproducibly; the
component modules (:mod:`.plant`) turn a derived model into a component.
"""
