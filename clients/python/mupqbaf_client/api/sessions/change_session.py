from http import HTTPStatus
from typing import Any
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.change_set import ChangeSet
from ...models.problem import Problem
from ...models.session_view import SessionView
from ...types import UNSET, Response, Unset


def _get_kwargs(
    id: UUID,
    *,
    body: ChangeSet,
    if_match: str | Unset = UNSET,
    idempotency_key: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(if_match, Unset):
        headers["If-Match"] = if_match

    if not isinstance(idempotency_key, Unset):
        headers["Idempotency-Key"] = idempotency_key

    _kwargs: dict[str, Any] = {
        "method": "patch",
        "url": "/v1/sessions/{id}".format(
            id=quote(str(id), safe=""),
        ),
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Problem | SessionView | None:
    if response.status_code == 200:
        response_200 = SessionView.from_dict(response.json())

        return response_200

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 404:
        response_404 = Problem.from_dict(response.json())

        return response_404

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 409:
        response_409 = Problem.from_dict(response.json())

        return response_409

    if response.status_code == 412:
        response_412 = Problem.from_dict(response.json())

        return response_412

    if response.status_code == 413:
        response_413 = Problem.from_dict(response.json())

        return response_413

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 415:
        response_415 = Problem.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Problem | SessionView]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: ChangeSet,
    if_match: str | Unset = UNSET,
    idempotency_key: str | Unset = UNSET,
) -> Response[Problem | SessionView]:
    """Applies one change set atomically and records it as one event; the version increases by one.
    With `If-Match: "<version>"` the change is made only if the session is still at that version.
    With `Idempotency-Key`, a retry answers the first outcome and applies nothing. A change handed
    to the commit answers its real outcome even past the request timeout (never a 503 for a
    committed change).

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        idempotency_key (str | Unset):
        body (ChangeSet): Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically
            (all or nothing). Within a
            change set, added arguments and relations come first (so the other fields may name them),
            then
            deactivations, activations, base scores, preferences, semantics and tie policy. Example:
            {'activate': ['T3'], 'actor': 'robot-1'}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | SessionView]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        if_match=if_match,
        idempotency_key=idempotency_key,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: ChangeSet,
    if_match: str | Unset = UNSET,
    idempotency_key: str | Unset = UNSET,
) -> Problem | SessionView | None:
    """Applies one change set atomically and records it as one event; the version increases by one.
    With `If-Match: "<version>"` the change is made only if the session is still at that version.
    With `Idempotency-Key`, a retry answers the first outcome and applies nothing. A change handed
    to the commit answers its real outcome even past the request timeout (never a 503 for a
    committed change).

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        idempotency_key (str | Unset):
        body (ChangeSet): Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically
            (all or nothing). Within a
            change set, added arguments and relations come first (so the other fields may name them),
            then
            deactivations, activations, base scores, preferences, semantics and tie policy. Example:
            {'activate': ['T3'], 'actor': 'robot-1'}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | SessionView
    """

    return sync_detailed(
        id=id,
        client=client,
        body=body,
        if_match=if_match,
        idempotency_key=idempotency_key,
    ).parsed


async def asyncio_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: ChangeSet,
    if_match: str | Unset = UNSET,
    idempotency_key: str | Unset = UNSET,
) -> Response[Problem | SessionView]:
    """Applies one change set atomically and records it as one event; the version increases by one.
    With `If-Match: "<version>"` the change is made only if the session is still at that version.
    With `Idempotency-Key`, a retry answers the first outcome and applies nothing. A change handed
    to the commit answers its real outcome even past the request timeout (never a 503 for a
    committed change).

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        idempotency_key (str | Unset):
        body (ChangeSet): Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically
            (all or nothing). Within a
            change set, added arguments and relations come first (so the other fields may name them),
            then
            deactivations, activations, base scores, preferences, semantics and tie policy. Example:
            {'activate': ['T3'], 'actor': 'robot-1'}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | SessionView]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        if_match=if_match,
        idempotency_key=idempotency_key,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: ChangeSet,
    if_match: str | Unset = UNSET,
    idempotency_key: str | Unset = UNSET,
) -> Problem | SessionView | None:
    """Applies one change set atomically and records it as one event; the version increases by one.
    With `If-Match: "<version>"` the change is made only if the session is still at that version.
    With `Idempotency-Key`, a retry answers the first outcome and applies nothing. A change handed
    to the commit answers its real outcome even past the request timeout (never a 503 for a
    committed change).

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        idempotency_key (str | Unset):
        body (ChangeSet): Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically
            (all or nothing). Within a
            change set, added arguments and relations come first (so the other fields may name them),
            then
            deactivations, activations, base scores, preferences, semantics and tie policy. Example:
            {'activate': ['T3'], 'actor': 'robot-1'}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | SessionView
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            body=body,
            if_match=if_match,
            idempotency_key=idempotency_key,
        )
    ).parsed
