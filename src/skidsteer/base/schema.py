"""File schemas: one pydantic model per file kind, checked on load, with clear errors.

A file that skidsteer reads (a fit JSON, a map JSON) is validated against its schema before
any value is used: types are strict (a JSON ``true`` is not a number, ``"false"`` is not a
boolean, ``"1.5"`` is not a number), numbers are finite, required keys are present. The
first problem becomes an :class:`~skidsteer.base.errors.InputError` naming the file and
the key path (``fit.json: fits.icr.parameters.x_icr: must be a finite real number (got
'0.1')``). pydantic is imported only when a file is checked.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from pydantic import BaseModel

from .errors import InputError

Model = TypeVar("Model", bound="BaseModel")

__all__ = ["validate", "STRICT"]

#: Configuration of every schema: strict types, no NaN or infinities, extra keys kept.
STRICT = {"strict": True, "allow_inf_nan": False, "extra": "allow"}

_RULES = {
    "float_type": "must be a finite real number",
    "float_parsing": "must be a finite real number",
    "finite_number": "must be a finite real number",
    "int_type": "must be a whole number",
    "bool_type": "must be true or false (a JSON boolean)",
    "string_type": "must be a string",
    "dict_type": "must be a JSON object",
    "model_type": "must be a JSON object",
    "model_attributes_type": "must be a JSON object",
    "list_type": "must be a JSON array",
    "missing": "is missing",
    "literal_error": "must be one of {expected}",
    "too_short": "must have at least {min_length} items",
}


def validate(model_cls: type[Model], data: Any, where: str) -> Model:
    """``model_cls.model_validate(data)``, or an :class:`InputError` for the first problem:
    ``where: key.path``, the rule broken and the value found."""
    from pydantic import ValidationError

    try:
        return model_cls.model_validate(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        loc = ".".join(str(k) for k in err["loc"])
        rule = _RULES.get(err["type"])
        if rule is None:
            rule = err["msg"][:1].lower() + err["msg"][1:]
        else:
            rule = rule.format(**(err.get("ctx") or {}))
        value = None if err["type"] == "missing" else _brief(err.get("input"))
        raise InputError(f"{where}: {loc}" if loc else where, rule, value) from None


def _brief(value: Any) -> Any:
    if isinstance(value, (dict, list)):
        return f"a JSON {'object' if isinstance(value, dict) else 'array'}"
    return value
