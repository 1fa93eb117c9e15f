"""A coefficient's formula text as a JSBSim ``<function>`` body, by translation, never evaluation.

The coefficients file states each model as text (``"A * alpha / (B + sqrt(1 - mach**2))"``):
names (``alpha`` [deg], ``mach``, the fitted parameters), numbers, ``+ - * / **``, unary minus
and the calls ``sqrt(x)`` and ``abs(x)``. :func:`formula_element` parses it with :mod:`ast` and
maps each node onto the JSBSim function element of the same meaning (JSBSim's
``src/math/FGFunction.cpp``): ``+`` → ``<sum>``, ``-`` → ``<difference>``, ``*`` →
``<product>``, ``/`` → ``<quotient>``, ``**`` → ``<pow>``, ``sqrt`` → ``<sqrt>``, ``abs`` →
``<abs>``, a number → ``<value>``, a name → whatever element the caller binds it to (a
``<property>`` for a flight variable, a ``<value>`` for a parameter). Any other node (an
attribute, a subscript, another call, a comparison, a string) is refused with the formula and
the offending piece named, so a new fit model exports the same way as long as its formula stays
in this grammar, and a file cannot make the exporter run anything.

Numbers are written with Python's ``repr`` (the shortest text that reads back as the same
double); JSBSim reads them with ``atof``, so the values are bit-identical.
"""

from __future__ import annotations

import ast
from collections.abc import Callable, Mapping
from xml.etree.ElementTree import Element, SubElement

from tvcaero.errors import TvcaeroError


class FormulaError(TvcaeroError):
    """A formula outside the grammar the JSBSim export translates."""


_BINARY = {
    ast.Add: "sum",
    ast.Sub: "difference",
    ast.Mult: "product",
    ast.Div: "quotient",
    ast.Pow: "pow",
}
_CALLS = {"sqrt": "sqrt", "abs": "abs"}

#: A name's binding: a function that appends the element for that name to a parent.
Binding = Callable[[Element], Element]


def value_element(parent: Element, number: float) -> Element:
    """Append ``<value>number</value>`` (full double precision) to `parent`."""
    element = SubElement(parent, "value")
    element.text = repr(float(number))
    return element


def property_element(parent: Element, name: str) -> Element:
    """Append ``<property>name</property>`` to `parent`."""
    element = SubElement(parent, "property")
    element.text = name
    return element


def formula_element(
    parent: Element, formula: str, bindings: Mapping[str, Binding], where: str
) -> Element:
    """Append the JSBSim element computing `formula` to `parent` and return it.

    `bindings` maps every name the formula may use to the function that appends its element;
    `where` names the formula in messages (``"coefficients.CL.formula of fits/…json"``).
    """
    try:
        tree = ast.parse(formula, mode="eval")
    except SyntaxError as e:
        raise FormulaError(f"{where}: {formula!r} is not a formula ({e.msg})") from None
    return _translate(parent, tree.body, bindings, formula, where)


def _translate(parent: Element, node: ast.AST, bindings, formula: str, where: str) -> Element:
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        element = SubElement(parent, _BINARY[type(node.op)])
        _translate(element, node.left, bindings, formula, where)
        _translate(element, node.right, bindings, formula, where)
        return element
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        if isinstance(node.op, ast.UAdd):
            return _translate(parent, node.operand, bindings, formula, where)
        element = SubElement(parent, "product")
        value_element(element, -1.0)
        _translate(element, node.operand, bindings, formula, where)
        return element
    if isinstance(node, ast.Call) and _is_known_call(node):
        element = SubElement(parent, _CALLS[node.func.id])
        _translate(element, node.args[0], bindings, formula, where)
        return element
    if isinstance(node, ast.Name) and node.id in bindings:
        return bindings[node.id](parent)
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return value_element(parent, node.value)
    raise FormulaError(
        f"{where}: {formula!r}: cannot export {ast.unparse(node)!r} to JSBSim; formulas may use "
        f"the names {', '.join(sorted(bindings))}, numbers, + - * / **, unary minus, "
        "sqrt(x) and abs(x)"
    )


def _is_known_call(node: ast.Call) -> bool:
    return (
        isinstance(node.func, ast.Name)
        and node.func.id in _CALLS
        and len(node.args) == 1
        and not node.keywords
    )
