from http import HTTPStatus
from typing import Any
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.interaction_migration_view import InteractionMigrationView
from ...models.migrate_interaction_request import MigrateInteractionRequest
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    id: UUID,
    *,
    body: MigrateInteractionRequest,
    if_match: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(if_match, Unset):
        headers["If-Match"] = if_match

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/interactions/{id}/migrate".format(
            id=quote(str(id), safe=""),
        ),
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> InteractionMigrationView | Problem | None:
    if response.status_code == 200:
        response_200 = InteractionMigrationView.from_dict(response.json())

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
) -> Response[InteractionMigrationView | Problem]:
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
    body: MigrateInteractionRequest,
    if_match: str | Unset = UNSET,
) -> Response[InteractionMigrationView | Problem]:
    """Moves features of an interaction onto revisions of their frameworks in one transaction: each
    named feature's session gets its migration event (as `POST /v1/sessions/{id}/migrate`), and
    the interaction one event naming the sessions' new versions; when one feature cannot be
    carried, nothing moves (422 naming `revisions.<feature>` and why). Naming only features that
    already run on their revisions writes nothing (`migrated: false`). With `If-Match` on the
    interaction's version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateInteractionRequest): Body of `POST /v1/interactions/{id}/migrate`. Example:
            {'revisions': {'repeat': 1, 'speed': 1}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[InteractionMigrationView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        if_match=if_match,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateInteractionRequest,
    if_match: str | Unset = UNSET,
) -> InteractionMigrationView | Problem | None:
    """Moves features of an interaction onto revisions of their frameworks in one transaction: each
    named feature's session gets its migration event (as `POST /v1/sessions/{id}/migrate`), and
    the interaction one event naming the sessions' new versions; when one feature cannot be
    carried, nothing moves (422 naming `revisions.<feature>` and why). Naming only features that
    already run on their revisions writes nothing (`migrated: false`). With `If-Match` on the
    interaction's version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateInteractionRequest): Body of `POST /v1/interactions/{id}/migrate`. Example:
            {'revisions': {'repeat': 1, 'speed': 1}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        InteractionMigrationView | Problem
    """

    return sync_detailed(
        id=id,
        client=client,
        body=body,
        if_match=if_match,
    ).parsed


async def asyncio_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateInteractionRequest,
    if_match: str | Unset = UNSET,
) -> Response[InteractionMigrationView | Problem]:
    """Moves features of an interaction onto revisions of their frameworks in one transaction: each
    named feature's session gets its migration event (as `POST /v1/sessions/{id}/migrate`), and
    the interaction one event naming the sessions' new versions; when one feature cannot be
    carried, nothing moves (422 naming `revisions.<feature>` and why). Naming only features that
    already run on their revisions writes nothing (`migrated: false`). With `If-Match` on the
    interaction's version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateInteractionRequest): Body of `POST /v1/interactions/{id}/migrate`. Example:
            {'revisions': {'repeat': 1, 'speed': 1}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[InteractionMigrationView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        if_match=if_match,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateInteractionRequest,
    if_match: str | Unset = UNSET,
) -> InteractionMigrationView | Problem | None:
    """Moves features of an interaction onto revisions of their frameworks in one transaction: each
    named feature's session gets its migration event (as `POST /v1/sessions/{id}/migrate`), and
    the interaction one event naming the sessions' new versions; when one feature cannot be
    carried, nothing moves (422 naming `revisions.<feature>` and why). Naming only features that
    already run on their revisions writes nothing (`migrated: false`). With `If-Match` on the
    interaction's version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateInteractionRequest): Body of `POST /v1/interactions/{id}/migrate`. Example:
            {'revisions': {'repeat': 1, 'speed': 1}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        InteractionMigrationView | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            body=body,
            if_match=if_match,
        )
    ).parsed
