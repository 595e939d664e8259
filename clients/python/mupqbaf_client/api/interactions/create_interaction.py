from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.create_interaction import CreateInteraction
from ...models.interaction_view import InteractionView
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    *,
    body: CreateInteraction,
    idempotency_key: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(idempotency_key, Unset):
        headers["Idempotency-Key"] = idempotency_key

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/interactions",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> InteractionView | Problem | None:
    if response.status_code == 201:
        response_201 = InteractionView.from_dict(response.json())

        return response_201

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 409:
        response_409 = Problem.from_dict(response.json())

        return response_409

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
) -> Response[InteractionView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    body: CreateInteraction,
    idempotency_key: str | Unset = UNSET,
) -> Response[InteractionView | Problem]:
    """Creates an interaction: one session per feature, each from its framework (a full session with
    its own log, labelled `interaction=<id>` and `feature=<name>` beside the interaction's
    labels), with the shared observations `active` and `base_scores` applied to every feature
    that has them; all in one transaction.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateInteraction): Body of `POST /v1/interactions` (and of `mupqbaf evaluate` for a
            stateless answer). Example: {'active': ['CG4', 'CG5', 'CR3', 'CGS1', 'CRS2'], 'actor':
            'robot-1', 'features': {'repeat': {'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}},
            'speed': {'framework': 'robot-speed', 'preferences': {'care_recipient': {'very_slow':
            '+'}, 'caregiver': {'fast': '+'}}}}, 'labels': {'room': '3B'}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[InteractionView | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
        idempotency_key=idempotency_key,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    body: CreateInteraction,
    idempotency_key: str | Unset = UNSET,
) -> InteractionView | Problem | None:
    """Creates an interaction: one session per feature, each from its framework (a full session with
    its own log, labelled `interaction=<id>` and `feature=<name>` beside the interaction's
    labels), with the shared observations `active` and `base_scores` applied to every feature
    that has them; all in one transaction.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateInteraction): Body of `POST /v1/interactions` (and of `mupqbaf evaluate` for a
            stateless answer). Example: {'active': ['CG4', 'CG5', 'CR3', 'CGS1', 'CRS2'], 'actor':
            'robot-1', 'features': {'repeat': {'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}},
            'speed': {'framework': 'robot-speed', 'preferences': {'care_recipient': {'very_slow':
            '+'}, 'caregiver': {'fast': '+'}}}}, 'labels': {'room': '3B'}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        InteractionView | Problem
    """

    return sync_detailed(
        client=client,
        body=body,
        idempotency_key=idempotency_key,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    body: CreateInteraction,
    idempotency_key: str | Unset = UNSET,
) -> Response[InteractionView | Problem]:
    """Creates an interaction: one session per feature, each from its framework (a full session with
    its own log, labelled `interaction=<id>` and `feature=<name>` beside the interaction's
    labels), with the shared observations `active` and `base_scores` applied to every feature
    that has them; all in one transaction.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateInteraction): Body of `POST /v1/interactions` (and of `mupqbaf evaluate` for a
            stateless answer). Example: {'active': ['CG4', 'CG5', 'CR3', 'CGS1', 'CRS2'], 'actor':
            'robot-1', 'features': {'repeat': {'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}},
            'speed': {'framework': 'robot-speed', 'preferences': {'care_recipient': {'very_slow':
            '+'}, 'caregiver': {'fast': '+'}}}}, 'labels': {'room': '3B'}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[InteractionView | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
        idempotency_key=idempotency_key,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    body: CreateInteraction,
    idempotency_key: str | Unset = UNSET,
) -> InteractionView | Problem | None:
    """Creates an interaction: one session per feature, each from its framework (a full session with
    its own log, labelled `interaction=<id>` and `feature=<name>` beside the interaction's
    labels), with the shared observations `active` and `base_scores` applied to every feature
    that has them; all in one transaction.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateInteraction): Body of `POST /v1/interactions` (and of `mupqbaf evaluate` for a
            stateless answer). Example: {'active': ['CG4', 'CG5', 'CR3', 'CGS1', 'CRS2'], 'actor':
            'robot-1', 'features': {'repeat': {'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}},
            'speed': {'framework': 'robot-speed', 'preferences': {'care_recipient': {'very_slow':
            '+'}, 'caregiver': {'fast': '+'}}}}, 'labels': {'room': '3B'}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        InteractionView | Problem
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
            idempotency_key=idempotency_key,
        )
    ).parsed
