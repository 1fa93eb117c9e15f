"""Speed devices of the Monte Carlo flight (issue 22): the same flight, computed with less work.

- :func:`gate`: a JSBSim channel whose outputs have become constants is not run. JSBSim's
  channel attribute ``execute`` names a property: while it is 0 the channel's components do
  not run and their outputs hold their last values (``FGFCSChannel::Execute``). A gate
  channel before it runs every step and sets that property to 0 only when the channel's
  inputs are in the region where its outputs are constants (`settled`, an expression on the
  inputs) both now and at the channel's last execution (recorded by a last component of the
  channel, from the same inputs its outputs used): the held outputs are then those constants,
  the values the channel would compute. Where the inputs only grow (the time), the channel
  stops itself after its first settled execution, with no gate channel. Gated: the wind
  above the shear's ceiling after the gust (:func:`tvcaero.control.fcs.wind_system`) and the
  controller once the reference thrust is 0 for good
  (:func:`tvcaero.control.fcs.controller_system`): they run about a third of a flight's
  steps. Premise test: ``tests/test_montecarlo_speed.py`` flies gated and ungated systems and
  requires the same records, bit for bit.
- :func:`shared_system`: a ``<system>`` every flight of a run loads, written once to a file
  and referenced by ``<system file="…">`` (an absolute path: ``FGModelLoader::Open`` reads it
  as it would read the element inline), so a flight's root does not serialise it again (the
  controller's reference tables are most of the aircraft file). Premise test: the same file.
"""

from __future__ import annotations

from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

from tvcaero.export.jsbsim import xml_text
from tvcaero.files import write_atomic

GATES = "fcs/tvcaero/gates"


def gate(system: Element, channel: Element, name: str, settled, lasting: bool = False) -> None:
    """Run `channel` (a channel of `system`) only while its outputs can still change:
    `settled` builds (``tvcaero.control.fcs.op``) the expression that is 1 when the channel's
    inputs are where its outputs are constants (module docstring). `lasting`: once settled,
    settled for good (its inputs only grow, as the time does), so no gate channel: the
    channel's last component stops it after its first settled execution."""
    run, last = f"{GATES}/{name}-run", f"{GATES}/{name}-settled"
    declared = [(run, "1.0")]
    if lasting:
        component = SubElement(channel, "fcs_function", name=f"{run}-next")
        settled(SubElement(SubElement(component, "function"), "not"))
        SubElement(component, "output").text = run
    else:
        gate_channel = Element("channel", name=f"{name} gate")
        component = SubElement(gate_channel, "fcs_function", name=f"{run}-next")
        both = SubElement(SubElement(SubElement(component, "function"), "not"), "and")
        SubElement(both, "property").text = last  # first: while 0, `settled` is not evaluated
        settled(both)
        SubElement(component, "output").text = run
        system.insert(list(system).index(channel), gate_channel)
        component = SubElement(channel, "fcs_function", name=f"{last}-next")
        settled(SubElement(component, "function"))
        SubElement(component, "output").text = last
        declared.append((last, "0.0"))
    for prop, value in declared:
        declaration = Element("property", value=value)
        declaration.text = prop
        system.insert(0, declaration)
    channel.set("execute", run)


def shared_system(system: Element, path: str | Path) -> Element:
    """Write `system` to `path` once; the ``<system file="…">`` element that loads it."""
    path = Path(path).resolve()
    write_atomic(path, xml_text(system))
    return Element("system", file=str(path))
