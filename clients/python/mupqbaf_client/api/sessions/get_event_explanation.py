from http import HTTPStatus
from typing import Any
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.change_explanation_view import ChangeExplanationView
from ...models.problem import Problem
from ...types import Response


def _get_kwargs(
    id: UUID,
    version: int,
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/sessions/{id}/events/{version}/explanation".format(
            id=quote(str(id), safe=""),
            version=quote(str(version), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ChangeExplanationView | Problem | None:
    if response.status_code == 200:
        response_200 = ChangeExplanationView.from_dict(response.json())

        return response_200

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

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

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
) -> Response[ChangeExplanationView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: UUID,
    version: int,
    *,
    client: AuthenticatedClient,
) -> Response[ChangeExplanationView | Problem]:
    """Why the decision at `version` is what it is, against `version − 1`: the change explanation of
    the event at `version`, both states rebuilt from the event log (as for past decisions); the
    creation (version 1) against the framework's initial state. Events whose decision differs
    from the previous one link here (`explanation`). 404 for versions the session does not have.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        version (int):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ChangeExplanationView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        version=version,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: UUID,
    version: int,
    *,
    client: AuthenticatedClient,
) -> ChangeExplanationView | Problem | None:
    """Why the decision at `version` is what it is, against `version − 1`: the change explanation of
    the event at `version`, both states rebuilt from the event log (as for past decisions); the
    creation (version 1) against the framework's initial state. Events whose decision differs
    from the previous one link here (`explanation`). 404 for versions the session does not have.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        version (int):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ChangeExplanationView | Problem
    """

    return sync_detailed(
        id=id,
        version=version,
        client=client,
    ).parsed


async def asyncio_detailed(
    id: UUID,
    version: int,
    *,
    client: AuthenticatedClient,
) -> Response[ChangeExplanationView | Problem]:
    """Why the decision at `version` is what it is, against `version − 1`: the change explanation of
    the event at `version`, both states rebuilt from the event log (as for past decisions); the
    creation (version 1) against the framework's initial state. Events whose decision differs
    from the previous one link here (`explanation`). 404 for versions the session does not have.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        version (int):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ChangeExplanationView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        version=version,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: UUID,
    version: int,
    *,
    client: AuthenticatedClient,
) -> ChangeExplanationView | Problem | None:
    """Why the decision at `version` is what it is, against `version − 1`: the change explanation of
    the event at `version`, both states rebuilt from the event log (as for past decisions); the
    creation (version 1) against the framework's initial state. Events whose decision differs
    from the previous one link here (`explanation`). 404 for versions the session does not have.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        version (int):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ChangeExplanationView | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            version=version,
            client=client,
        )
    ).parsed
