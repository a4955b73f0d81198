"""The service's one error vocabulary and the handlers that render it.

Every error response has the body ``{"error": code, "detail": message}``
(plus ``"details"`` with machine-readable context when there is any):

* :class:`vsl_sp.errors.VslError` and subclasses: status by the error's
  ``code`` (:data:`STATUS_BY_CODE`; 422 for every other code).
  ``PlannerTimeoutError`` is 422 (``planner_timeout``): the request was well
  formed and the server is healthy; the problem given was too hard for the
  time allowed, so the client should change the request (a larger
  ``timeout_s``, another planner), which is what 4xx says.
* request validation (malformed JSON, schema violations): 422 ``validation_error``
  with pydantic's items under ``"errors"``.
* Starlette HTTP errors (unknown route 404, wrong method 405, 413): same shape;
  a 400 from body parsing (not UTF-8, JSON nested too deep, multipart without
  boundary) is answered 422 ``validation_error`` like any other unusable body.
* anything else: 500 ``internal_error`` without internals; the test suite
  checks that no input reaches it.
"""

from __future__ import annotations

import logging
import math
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from vsl_sp.errors import NotFoundError, VslError

log = logging.getLogger("services")


class ServiceError(VslError):
    """Errors that exist only at the HTTP edge (auth, limits, conflicts)."""

    code = "service_error"


class UnauthorizedError(ServiceError):
    """A write was attempted without the configured API key."""

    code = "unauthorized"


class PayloadTooLargeError(ServiceError):
    """The request body exceeds ``max_body_bytes``."""

    code = "payload_too_large"


class ConflictError(ServiceError):
    """The request conflicts with the current state (e.g. no skills to execute with)."""

    code = "conflict"


class BusyError(ServiceError):
    """A lock the request needs stayed held by others past its timeout: retry later.

    409 (the request conflicts with another one in progress), not 503: no
    input may produce a 5xx. The response carries ``Retry-After``.
    """

    code = "busy"
    retry_after_s = 1


_HTTP_CODES: dict[int, str] = {
    400: "bad_request",
    401: "unauthorized",
    403: "forbidden",
    404: "not_found",
    405: "method_not_allowed",
    406: "not_acceptable",
    408: "request_timeout",
    413: "payload_too_large",
    415: "unsupported_media_type",
    422: "validation_error",
}


def error_body(code: str, detail: str, details: dict[str, Any] | None = None) -> dict[str, Any]:
    """The JSON body of every error response."""
    body: dict[str, Any] = {"error": code, "detail": _text_safe(detail)}
    if details:
        body["details"] = _json_safe(jsonable_encoder(details))  # NaN in details: text
    return body


#: The HTTP status of each error code that is not 422 (the library's and the
#: service's codes; the one place statuses are decided).
class QueueUnavailableError(BusyError):
    """The job queue (the broker) cannot be reached: nothing was queued; retry later."""

    code = "queue_unavailable"
    retry_after_s = 5


STATUS_BY_CODE: dict[str, int] = {
    NotFoundError.code: 404,
    UnauthorizedError.code: 401,
    PayloadTooLargeError.code: 413,
    ConflictError.code: 409,
    BusyError.code: 409,
    QueueUnavailableError.code: 409,
}


def status_of(exc: VslError) -> int:
    """HTTP status of a library/service error: by its code, 422 unless listed."""
    return STATUS_BY_CODE.get(exc.code, 422)


async def _vsl_error(_request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, VslError)
    headers: dict[str, str] | None = None
    if isinstance(exc, UnauthorizedError):
        headers = {"WWW-Authenticate": "Bearer"}
    elif isinstance(exc, BusyError):
        headers = {"Retry-After": str(exc.retry_after_s)}
    return JSONResponse(
        error_body(exc.code, exc.message, exc.details), status_code=status_of(exc), headers=headers
    )


def _text_safe(text: str) -> str:
    """``text`` with every lone UTF-16 surrogate written as its escape (``\\ud800``).

    JSON text may carry ``"\\ud800"``; Python decodes it to a string that
    UTF-8 cannot encode, so echoing it back would turn a 4xx into a 500.

    >>> _text_safe("ok\\ud800")
    'ok\\\\ud800'
    """
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def _json_safe(value: Any) -> Any:
    """``value`` with what JSON cannot encode made text.

    Non-finite floats (NaN, +-Infinity) become their text and lone surrogates
    their escapes: pydantic echoes the offending input (and constraint
    context) back, and neither may turn a 422 into a 500.
    """
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, str):
        return _text_safe(value)
    if isinstance(value, dict):
        return {_json_safe(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


async def _validation_error(_request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = _json_safe(
        jsonable_encoder(exc.errors(), custom_encoder={bytes: lambda b: f"<{len(b)} bytes>"})
    )
    for item in errors:  # never echo huge inputs back
        if isinstance(item, dict) and isinstance(item.get("input"), str | list | dict):
            text = str(item["input"])
            if len(text) > 200:
                item["input"] = text[:200] + "..."
    first = errors[0] if errors else {}
    where = ".".join(str(p) for p in first.get("loc", ()))
    detail = f"{where}: {first.get('msg', 'invalid request')}" if first else "invalid request"
    body = error_body("validation_error", detail)
    body["errors"] = errors
    return JSONResponse(body, status_code=422)


def _unparseable_body(exc: StarletteHTTPException) -> JSONResponse:
    """422 ``validation_error`` for a 400 from body parsing.

    FastAPI answers 400 "There was an error parsing the body" when decoding
    fails (bytes that are not UTF-8, JSON nested past the recursion limit)
    and Starlette 400 for malformed multipart (no boundary); the service
    answers every unusable body with 422, naming the cause.
    """
    cause = exc.__cause__
    reason = str(exc.detail)
    if cause is not None:
        text = str(cause) or type(cause).__name__
        reason = f"{reason}: {text[:160]}"
    detail = f"body: unparseable request body ({reason})"
    body = error_body("validation_error", detail)
    body["errors"] = [{"type": "body_unparseable", "loc": ["body"], "msg": detail}]
    return JSONResponse(body, status_code=422)


async def _http_error(_request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, StarletteHTTPException)
    if exc.status_code == 400:  # a body FastAPI/Starlette could not parse: 422 like bad JSON
        return _unparseable_body(exc)
    code = _HTTP_CODES.get(exc.status_code, f"http_{exc.status_code}")
    return JSONResponse(
        error_body(code, str(exc.detail)),
        status_code=exc.status_code,
        headers=getattr(exc, "headers", None),
    )


#: psycopg2's refusal of a string with a NUL character (PostgreSQL text cannot hold one).
_NUL_REFUSAL = "cannot contain NUL (0x00) characters"


async def _value_error(request: Request, exc: Exception) -> JSONResponse:
    """A text value with a NUL character that reached PostgreSQL is the client's fault: 422.

    Ids are checked before any query and validated fields refuse NUL; this is
    the net under any other string field (the request's transaction is rolled
    back, so nothing is stored). Any other ValueError is an internal error.
    """
    if _NUL_REFUSAL in str(exc):
        return JSONResponse(
            error_body("invalid_input", "text values must not contain NUL (\\u0000) characters"),
            status_code=422,
        )
    return await _unexpected(request, exc)


async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
    log.exception("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return JSONResponse(
        error_body("internal_error", "internal server error; see the server log"), status_code=500
    )


def install_error_handlers(app: FastAPI) -> None:
    """Register the handlers above on ``app``."""
    app.add_exception_handler(VslError, _vsl_error)
    app.add_exception_handler(RequestValidationError, _validation_error)
    app.add_exception_handler(StarletteHTTPException, _http_error)
    app.add_exception_handler(ValueError, _value_error)
    app.add_exception_handler(Exception, _unexpected)


#: Response documentation shared by every route (OpenAPI).
ERROR_EXAMPLE: dict[str, Any] = {"error": "not_found", "detail": "no task with id '1234'"}
